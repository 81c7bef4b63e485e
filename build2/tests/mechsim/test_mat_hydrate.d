build2/tests/mechsim/test_mat_hydrate.o: tests/mechsim/test_mat_hydrate.c \
 tests/testlib.h mechsim/mat_hydrate.h mechsim/mat_mohr_coulomb.h \
 common/status.h
tests/testlib.h:
mechsim/mat_hydrate.h:
mechsim/mat_mohr_coulomb.h:
common/status.h:
