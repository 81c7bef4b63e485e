build2/tests/flowsim/test_fs_runs.o: tests/flowsim/test_fs_runs.c \
 tests/testlib.h tests/flowsim/test_fs_util.h exchange/series.h \
 common/fsutil.h common/fault.h exchange/fields.h exchange/header.h \
 exchange/schema.h exchange/mesh.h common/status.h
tests/testlib.h:
tests/flowsim/test_fs_util.h:
exchange/series.h:
common/fsutil.h:
common/fault.h:
exchange/fields.h:
exchange/header.h:
exchange/schema.h:
exchange/mesh.h:
common/status.h:
