build2/tests/flowsim/test_prop_sanity.o: tests/flowsim/test_prop_sanity.c \
 tests/testlib.h flowsim/prop_hydrate_eq.h flowsim/prop_water.h \
 flowsim/prop_methane.h flowsim/prop_solubility.h flowsim/prop_const.h \
 common/status.h
tests/testlib.h:
flowsim/prop_hydrate_eq.h:
flowsim/prop_water.h:
flowsim/prop_methane.h:
flowsim/prop_solubility.h:
flowsim/prop_const.h:
common/status.h:
