build2/tests/mechsim/test_mat_mohr_coulomb.o: \
 tests/mechsim/test_mat_mohr_coulomb.c tests/testlib.h \
 mechsim/mat_mohr_coulomb.h mechsim/mat_elastic.h mechsim/mat_tensor.h \
 common/status.h
tests/testlib.h:
mechsim/mat_mohr_coulomb.h:
mechsim/mat_elastic.h:
mechsim/mat_tensor.h:
common/status.h:
