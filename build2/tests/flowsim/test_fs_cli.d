build2/tests/flowsim/test_fs_cli.o: tests/flowsim/test_fs_cli.c \
 tests/testlib.h
tests/testlib.h:
