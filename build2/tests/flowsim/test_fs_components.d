build2/tests/flowsim/test_fs_components.o: \
 tests/flowsim/test_fs_components.c tests/testlib.h \
 flowsim/prop_hydrate_eq.h
tests/testlib.h:
flowsim/prop_hydrate_eq.h:
