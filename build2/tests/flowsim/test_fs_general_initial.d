build2/tests/flowsim/test_fs_general_initial.o: \
 tests/flowsim/test_fs_general_initial.c tests/testlib.h \
 tests/flowsim/test_fs_util.h common/status.h exchange/series.h \
 common/fsutil.h common/fault.h exchange/fields.h exchange/header.h \
 exchange/schema.h exchange/mesh.h
tests/testlib.h:
tests/flowsim/test_fs_util.h:
common/status.h:
exchange/series.h:
common/fsutil.h:
common/fault.h:
exchange/fields.h:
exchange/header.h:
exchange/schema.h:
exchange/mesh.h:
