build2/tests/flowsim/test_prop_ice.o: tests/flowsim/test_prop_ice.c \
 tests/testlib.h flowsim/prop_ice.h flowsim/prop_water.h \
 flowsim/prop_const.h common/status.h
tests/testlib.h:
flowsim/prop_ice.h:
flowsim/prop_water.h:
flowsim/prop_const.h:
common/status.h:
