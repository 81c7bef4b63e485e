build2/tests/runner.o: tests/runner.c tests/testlib.h
tests/testlib.h:
