build2/tests/exchange/test_ex_maps.o: tests/exchange/test_ex_maps.c \
 tests/exchange/../testlib.h
tests/exchange/../testlib.h:
