build2/tests/flowsim/test_fs_tough_mesh.o: \
 tests/flowsim/test_fs_tough_mesh.c tests/testlib.h \
 tests/flowsim/test_fs_util.h common/mesh.h common/scene.h common/scene.h \
 common/status.h common/tough_mesh.h common/mesh.h
tests/testlib.h:
tests/flowsim/test_fs_util.h:
common/mesh.h:
common/scene.h:
common/scene.h:
common/status.h:
common/tough_mesh.h:
common/mesh.h:
