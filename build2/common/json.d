build2/common/json.o: common/json.c common/json.h common/fsutil.h \
 common/fault.h common/status.h
common/json.h:
common/fsutil.h:
common/fault.h:
common/status.h:
