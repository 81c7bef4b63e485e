build2/tests/flowsim/test_prop_capillary.o: \
 tests/flowsim/test_prop_capillary.c tests/testlib.h \
 flowsim/prop_capillary.h
tests/testlib.h:
flowsim/prop_capillary.h:
