build2/tests/mechsim/test_ms_summary.o: tests/mechsim/test_ms_summary.c \
 tests/testlib.h
tests/testlib.h:
