build2/common/saamg.o: common/saamg.c common/saamg.h common/status.h \
 common/hugepage.h
common/saamg.h:
common/status.h:
common/hugepage.h:
