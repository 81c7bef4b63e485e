build2/tests/flowsim/test_prop_methane.o: \
 tests/flowsim/test_prop_methane.c tests/testlib.h flowsim/prop_methane.h \
 flowsim/prop_methane_sw.h flowsim/prop_methane_tab.h \
 flowsim/prop_const.h common/status.h
tests/testlib.h:
flowsim/prop_methane.h:
flowsim/prop_methane_sw.h:
flowsim/prop_methane_tab.h:
flowsim/prop_const.h:
common/status.h:
