build2/tests/common/test_amg.o: tests/common/test_amg.c tests/testlib.h \
 common/amg.h common/status.h
tests/testlib.h:
common/amg.h:
common/status.h:
