build2/tests/flowsim/test_prop_conductivity.o: \
 tests/flowsim/test_prop_conductivity.c tests/testlib.h \
 flowsim/prop_conductivity.h
tests/testlib.h:
flowsim/prop_conductivity.h:
