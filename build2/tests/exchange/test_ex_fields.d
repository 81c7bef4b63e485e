build2/tests/exchange/test_ex_fields.o: tests/exchange/test_ex_fields.c \
 tests/testlib.h exchange/fields.h common/status.h
tests/testlib.h:
exchange/fields.h:
common/status.h:
