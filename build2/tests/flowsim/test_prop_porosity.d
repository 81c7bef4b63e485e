build2/tests/flowsim/test_prop_porosity.o: \
 tests/flowsim/test_prop_porosity.c tests/testlib.h \
 flowsim/prop_porosity.h
tests/testlib.h:
flowsim/prop_porosity.h:
