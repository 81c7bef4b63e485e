build2/tests/coupler/test_cp_run.o: tests/coupler/test_cp_run.c \
 tests/testlib.h common/exact.h exchange/reader.h exchange/header.h \
 exchange/schema.h exchange/fields.h exchange/runpath.h
tests/testlib.h:
common/exact.h:
exchange/reader.h:
exchange/header.h:
exchange/schema.h:
exchange/fields.h:
exchange/runpath.h:
