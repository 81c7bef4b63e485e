build2/tests/common/test_json.o: tests/common/test_json.c tests/testlib.h \
 common/json.h common/fsutil.h common/fault.h common/status.h \
 common/fsutil.h
tests/testlib.h:
common/json.h:
common/fsutil.h:
common/fault.h:
common/status.h:
common/fsutil.h:
