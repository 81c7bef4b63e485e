build2/tests/exchange/test_ex_summary.o: tests/exchange/test_ex_summary.c \
 tests/testlib.h exchange/summary.h common/json.h common/fsutil.h \
 common/fault.h common/scene.h common/status.h
tests/testlib.h:
exchange/summary.h:
common/json.h:
common/fsutil.h:
common/fault.h:
common/scene.h:
common/status.h:
