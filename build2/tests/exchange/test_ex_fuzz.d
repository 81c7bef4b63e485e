build2/tests/exchange/test_ex_fuzz.o: tests/exchange/test_ex_fuzz.c \
 tests/testlib.h tests/fuzzlib.h exchange/mesh.h common/fsutil.h \
 common/fault.h exchange/header.h exchange/schema.h exchange/fields.h \
 exchange/writer.h common/status.h
tests/testlib.h:
tests/fuzzlib.h:
exchange/mesh.h:
common/fsutil.h:
common/fault.h:
exchange/header.h:
exchange/schema.h:
exchange/fields.h:
exchange/writer.h:
common/status.h:
