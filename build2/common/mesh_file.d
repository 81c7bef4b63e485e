build2/common/mesh_file.o: common/mesh_file.c common/mesh_file.h \
 common/mesh.h common/scene.h common/gmsh.h common/grdecl.h \
 common/status.h common/tough_mesh.h
common/mesh_file.h:
common/mesh.h:
common/scene.h:
common/gmsh.h:
common/grdecl.h:
common/status.h:
common/tough_mesh.h:
