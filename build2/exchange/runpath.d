build2/exchange/runpath.o: exchange/runpath.c exchange/runpath.h \
 common/fsutil.h common/fault.h common/status.h
exchange/runpath.h:
common/fsutil.h:
common/fault.h:
common/status.h:
