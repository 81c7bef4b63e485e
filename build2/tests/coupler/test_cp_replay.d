build2/tests/coupler/test_cp_replay.o: tests/coupler/test_cp_replay.c \
 tests/testlib.h
tests/testlib.h:
