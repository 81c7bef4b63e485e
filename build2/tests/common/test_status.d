build2/tests/common/test_status.o: tests/common/test_status.c \
 tests/testlib.h common/status.h
tests/testlib.h:
common/status.h:
