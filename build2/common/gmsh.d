build2/common/gmsh.o: common/gmsh.c common/gmsh.h common/fsutil.h \
 common/fault.h common/status.h
common/gmsh.h:
common/fsutil.h:
common/fault.h:
common/status.h:
