build2/tests/flowsim/test_prop_water.o: tests/flowsim/test_prop_water.c \
 tests/testlib.h flowsim/prop_water.h common/status.h
tests/testlib.h:
flowsim/prop_water.h:
common/status.h:
