build2/tests/flowsim/test_fs_fuzz.o: tests/flowsim/test_fs_fuzz.c \
 tests/testlib.h tests/fuzzlib.h
tests/testlib.h:
tests/fuzzlib.h:
