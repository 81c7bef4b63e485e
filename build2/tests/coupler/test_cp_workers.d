build2/tests/coupler/test_cp_workers.o: tests/coupler/test_cp_workers.c \
 tests/testlib.h exchange/runpath.h exchange/summary.h common/json.h \
 common/fsutil.h common/fault.h common/scene.h coupler/cp_proc.h \
 common/status.h
tests/testlib.h:
exchange/runpath.h:
exchange/summary.h:
common/json.h:
common/fsutil.h:
common/fault.h:
common/scene.h:
coupler/cp_proc.h:
common/status.h:
