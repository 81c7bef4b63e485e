build2/tests/exchange/test_ex_xblock.o: tests/exchange/test_ex_xblock.c \
 tests/testlib.h exchange/cmdline.h exchange/xblock.h common/fsutil.h \
 common/fault.h exchange/fields.h exchange/header.h exchange/schema.h \
 common/status.h
tests/testlib.h:
exchange/cmdline.h:
exchange/xblock.h:
common/fsutil.h:
common/fault.h:
exchange/fields.h:
exchange/header.h:
exchange/schema.h:
common/status.h:
