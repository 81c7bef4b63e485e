build2/tests/exchange/test_ex_cmdline.o: tests/exchange/test_ex_cmdline.c \
 tests/testlib.h exchange/cmdline.h common/status.h
tests/testlib.h:
exchange/cmdline.h:
common/status.h:
