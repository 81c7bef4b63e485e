build2/common/grdecl.o: common/grdecl.c common/grdecl.h common/mesh.h \
 common/scene.h common/fsutil.h common/fault.h common/status.h
common/grdecl.h:
common/mesh.h:
common/scene.h:
common/fsutil.h:
common/fault.h:
common/status.h:
