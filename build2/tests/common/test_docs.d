build2/tests/common/test_docs.o: tests/common/test_docs.c tests/testlib.h
tests/testlib.h:
