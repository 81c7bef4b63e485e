build2/tests/flowsim/test_prop_relperm.o: \
 tests/flowsim/test_prop_relperm.c tests/testlib.h flowsim/prop_relperm.h
tests/testlib.h:
flowsim/prop_relperm.h:
