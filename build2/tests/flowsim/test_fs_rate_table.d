build2/tests/flowsim/test_fs_rate_table.o: \
 tests/flowsim/test_fs_rate_table.c tests/testlib.h \
 flowsim/fs_rate_table.h
tests/testlib.h:
flowsim/fs_rate_table.h:
