build2/tests/flowsim/test_fs_stiff.o: tests/flowsim/test_fs_stiff.c \
 tests/testlib.h tests/flowsim/test_fs_util.h
tests/testlib.h:
tests/flowsim/test_fs_util.h:
