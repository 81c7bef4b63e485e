build2/common/hugepage.o: common/hugepage.c common/hugepage.h
common/hugepage.h:
