build2/common/fsutil.o: common/fsutil.c common/fsutil.h common/fault.h \
 common/status.h
common/fsutil.h:
common/fault.h:
common/status.h:
