build2/tests/coupler/test_cp_mandel.o: tests/coupler/test_cp_mandel.c \
 tests/testlib.h coupler/cp_mandel.h common/exact.h
tests/testlib.h:
coupler/cp_mandel.h:
common/exact.h:
