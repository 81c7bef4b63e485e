build2/tests/coupler/test_cp_production.o: \
 tests/coupler/test_cp_production.c tests/testlib.h
tests/testlib.h:
