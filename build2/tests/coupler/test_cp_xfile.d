build2/tests/coupler/test_cp_xfile.o: tests/coupler/test_cp_xfile.c \
 tests/testlib.h coupler/cp_xfile.h exchange/header.h exchange/schema.h \
 exchange/fields.h exchange/xblock.h common/fsutil.h common/fault.h \
 common/status.h exchange/writer.h
tests/testlib.h:
coupler/cp_xfile.h:
exchange/header.h:
exchange/schema.h:
exchange/fields.h:
exchange/xblock.h:
common/fsutil.h:
common/fault.h:
common/status.h:
exchange/writer.h:
