build2/tests/flowsim/test_prop_hydrate_eq.o: \
 tests/flowsim/test_prop_hydrate_eq.c tests/testlib.h \
 flowsim/prop_hydrate_eq.h flowsim/prop_ice.h flowsim/prop_const.h \
 common/status.h
tests/testlib.h:
flowsim/prop_hydrate_eq.h:
flowsim/prop_ice.h:
flowsim/prop_const.h:
common/status.h:
