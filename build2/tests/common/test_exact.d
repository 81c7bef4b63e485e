build2/tests/common/test_exact.o: tests/common/test_exact.c \
 tests/testlib.h common/exact.h
tests/testlib.h:
common/exact.h:
