build2/tests/flowsim/test_prop_solubility.o: \
 tests/flowsim/test_prop_solubility.c tests/testlib.h \
 flowsim/prop_solubility.h flowsim/prop_methane.h flowsim/prop_const.h \
 common/status.h
tests/testlib.h:
flowsim/prop_solubility.h:
flowsim/prop_methane.h:
flowsim/prop_const.h:
common/status.h:
