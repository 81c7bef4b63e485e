build2/coupler/cp_mandel.o: coupler/cp_mandel.c coupler/cp_mandel.h \
 common/exact.h common/fsutil.h common/fault.h common/status.h
coupler/cp_mandel.h:
common/exact.h:
common/fsutil.h:
common/fault.h:
common/status.h:
