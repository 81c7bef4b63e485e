build2/tests/coupler/test_cp_newton_iterate.o: \
 tests/coupler/test_cp_newton_iterate.c tests/testlib.h
tests/testlib.h:
