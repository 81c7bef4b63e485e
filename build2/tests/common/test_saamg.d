build2/tests/common/test_saamg.o: tests/common/test_saamg.c \
 tests/testlib.h common/saamg.h common/sparse.h common/fault.h \
 common/status.h
tests/testlib.h:
common/saamg.h:
common/sparse.h:
common/fault.h:
common/status.h:
