build2/tests/common/test_mesh.o: tests/common/test_mesh.c tests/testlib.h \
 common/mesh.h common/scene.h common/scene.h common/status.h
tests/testlib.h:
common/mesh.h:
common/scene.h:
common/scene.h:
common/status.h:
