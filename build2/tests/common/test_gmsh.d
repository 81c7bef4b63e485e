build2/tests/common/test_gmsh.o: tests/common/test_gmsh.c tests/testlib.h \
 common/gmsh.h common/mesh.h common/scene.h common/mesh_file.h \
 common/mesh.h common/scene.h common/status.h
tests/testlib.h:
common/gmsh.h:
common/mesh.h:
common/scene.h:
common/mesh_file.h:
common/mesh.h:
common/scene.h:
common/status.h:
