build2/common/tough_mesh.o: common/tough_mesh.c common/tough_mesh.h \
 common/mesh.h common/scene.h common/fsutil.h common/fault.h \
 common/status.h
common/tough_mesh.h:
common/mesh.h:
common/scene.h:
common/fsutil.h:
common/fault.h:
common/status.h:
