build2/tests/mechsim/test_ms_protocol.o: tests/mechsim/test_ms_protocol.c \
 tests/testlib.h exchange/header.h exchange/schema.h exchange/fields.h \
 exchange/reader.h exchange/writer.h common/fsutil.h common/fault.h \
 common/status.h
tests/testlib.h:
exchange/header.h:
exchange/schema.h:
exchange/fields.h:
exchange/reader.h:
exchange/writer.h:
common/fsutil.h:
common/fault.h:
common/status.h:
