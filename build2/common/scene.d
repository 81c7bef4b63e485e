build2/common/scene.o: common/scene.c common/scene.h common/status.h \
 common/fsutil.h common/fault.h
common/scene.h:
common/status.h:
common/fsutil.h:
common/fault.h:
