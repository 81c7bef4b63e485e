build2/tests/flowsim/test_fs_tough_inactive.o: \
 tests/flowsim/test_fs_tough_inactive.c tests/testlib.h common/json.h \
 common/fsutil.h common/fault.h common/mesh.h common/scene.h \
 common/scene.h common/status.h common/tough_mesh.h common/mesh.h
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
