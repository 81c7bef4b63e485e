build2/tests/coupler/test_cp_tau.o: tests/coupler/test_cp_tau.c \
 tests/testlib.h
tests/testlib.h:
