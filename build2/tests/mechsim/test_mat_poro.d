build2/tests/mechsim/test_mat_poro.o: tests/mechsim/test_mat_poro.c \
 tests/testlib.h mechsim/mat_poro.h common/status.h
tests/testlib.h:
mechsim/mat_poro.h:
common/status.h:
