build2/exchange/summary.o: exchange/summary.c exchange/summary.h \
 common/json.h common/fsutil.h common/fault.h common/scene.h \
 common/status.h
exchange/summary.h:
common/json.h:
common/fsutil.h:
common/fault.h:
common/scene.h:
common/status.h:
