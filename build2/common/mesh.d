build2/common/mesh.o: common/mesh.c common/mesh.h common/scene.h \
 common/status.h
common/mesh.h:
common/scene.h:
common/status.h:
