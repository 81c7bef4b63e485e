build2/tests/coupler/test_cp_accel.o: tests/coupler/test_cp_accel.c \
 tests/testlib.h coupler/cp_accel.h
tests/testlib.h:
coupler/cp_accel.h:
