build2/tests/common/test_install.o: tests/common/test_install.c \
 tests/testlib.h
tests/testlib.h:
