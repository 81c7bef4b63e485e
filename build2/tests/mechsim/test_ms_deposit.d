build2/tests/mechsim/test_ms_deposit.o: tests/mechsim/test_ms_deposit.c \
 tests/testlib.h tests/mechsim/test_ms_util.h mechsim/model.h \
 common/scene.h common/mesh.h common/scene.h common/status.h \
 mechsim/deposit.h common/fsutil.h common/fault.h mechsim/ms_internal.h \
 common/fault.h mechsim/element.h mechsim/mat_ops.h mechsim/history.h \
 mechsim/sav.h mechsim/batch.h mechsim/solve.h exchange/xblock.h \
 exchange/fields.h exchange/header.h exchange/schema.h mechsim/summary.h
tests/testlib.h:
tests/mechsim/test_ms_util.h:
mechsim/model.h:
common/scene.h:
common/mesh.h:
common/scene.h:
common/status.h:
mechsim/deposit.h:
common/fsutil.h:
common/fault.h:
mechsim/ms_internal.h:
common/fault.h:
mechsim/element.h:
mechsim/mat_ops.h:
mechsim/history.h:
mechsim/sav.h:
mechsim/batch.h:
mechsim/solve.h:
exchange/xblock.h:
exchange/fields.h:
exchange/header.h:
exchange/schema.h:
mechsim/summary.h:
