build2/tests/common/test_fsutil.o: tests/common/test_fsutil.c \
 tests/testlib.h common/fsutil.h common/fault.h common/fault.h \
 common/status.h
tests/testlib.h:
common/fsutil.h:
common/fault.h:
common/fault.h:
common/status.h:
