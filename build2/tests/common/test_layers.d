build2/tests/common/test_layers.o: tests/common/test_layers.c \
 tests/testlib.h
tests/testlib.h:
