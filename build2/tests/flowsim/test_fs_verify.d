build2/tests/flowsim/test_fs_verify.o: tests/flowsim/test_fs_verify.c \
 tests/testlib.h
tests/testlib.h:
