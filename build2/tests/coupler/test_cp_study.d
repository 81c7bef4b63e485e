build2/tests/coupler/test_cp_study.o: tests/coupler/test_cp_study.c \
 tests/testlib.h
tests/testlib.h:
