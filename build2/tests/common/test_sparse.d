build2/tests/common/test_sparse.o: tests/common/test_sparse.c \
 tests/testlib.h common/sparse.h common/fault.h common/status.h
tests/testlib.h:
common/sparse.h:
common/fault.h:
common/status.h:
