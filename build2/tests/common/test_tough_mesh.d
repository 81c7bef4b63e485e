build2/tests/common/test_tough_mesh.o: tests/common/test_tough_mesh.c \
 tests/testlib.h common/mesh.h common/scene.h common/status.h \
 common/tough_mesh.h common/mesh.h
tests/testlib.h:
common/mesh.h:
common/scene.h:
common/status.h:
common/tough_mesh.h:
common/mesh.h:
