build2/tests/coupler/test_cp_resume.o: tests/coupler/test_cp_resume.c \
 tests/testlib.h tests/coupler/tiny_terzaghi.h
tests/testlib.h:
tests/coupler/tiny_terzaghi.h:
