build2/tests/flowsim/test_fs_tough_save.o: \
 tests/flowsim/test_fs_tough_save.c tests/testlib.h common/json.h \
 common/fsutil.h common/fault.h common/mesh.h common/scene.h \
 common/scene.h common/status.h common/tough_mesh.h common/mesh.h \
 exchange/series.h common/fsutil.h exchange/fields.h exchange/header.h \
 exchange/schema.h exchange/mesh.h
tests/testlib.h:
common/json.h:
common/fsutil.h:
common/fault.h:
common/mesh.h:
common/scene.h:
common/scene.h:
common/status.h:
common/tough_mesh.h:
common/mesh.h:
exchange/series.h:
common/fsutil.h:
exchange/fields.h:
exchange/header.h:
exchange/schema.h:
exchange/mesh.h:
