build2/tests/coupler/test_cp_warm.o: tests/coupler/test_cp_warm.c \
 tests/testlib.h tests/coupler/tiny_terzaghi.h exchange/reader.h \
 exchange/header.h exchange/schema.h exchange/fields.h exchange/runpath.h
tests/testlib.h:
tests/coupler/tiny_terzaghi.h:
exchange/reader.h:
exchange/header.h:
exchange/schema.h:
exchange/fields.h:
exchange/runpath.h:
