build2/tests/mechsim/test_ms_amg.o: tests/mechsim/test_ms_amg.c \
 tests/mechsim/test_ms_util.h tests/testlib.h mechsim/model.h \
 common/scene.h common/mesh.h common/scene.h common/status.h \
 mechsim/ms_internal.h common/fault.h mechsim/element.h mechsim/mat_ops.h \
 mechsim/io.h common/fsutil.h common/fault.h exchange/xblock.h \
 exchange/fields.h exchange/header.h exchange/schema.h common/sparse.h
tests/mechsim/test_ms_util.h:
tests/testlib.h:
mechsim/model.h:
common/scene.h:
common/mesh.h:
common/scene.h:
common/status.h:
mechsim/ms_internal.h:
common/fault.h:
mechsim/element.h:
mechsim/mat_ops.h:
mechsim/io.h:
common/fsutil.h:
common/fault.h:
exchange/xblock.h:
exchange/fields.h:
exchange/header.h:
exchange/schema.h:
common/sparse.h:
