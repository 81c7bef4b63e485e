build2/tests/mechsim/test_mat_elastic.o: tests/mechsim/test_mat_elastic.c \
 tests/testlib.h mechsim/mat_elastic.h mechsim/mat_tensor.h \
 common/status.h
tests/testlib.h:
mechsim/mat_elastic.h:
mechsim/mat_tensor.h:
common/status.h:
