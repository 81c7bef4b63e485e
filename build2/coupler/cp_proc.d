build2/coupler/cp_proc.o: coupler/cp_proc.c coupler/cp_proc.h \
 common/fsutil.h common/fault.h common/status.h exchange/cmdline.h
coupler/cp_proc.h:
common/fsutil.h:
common/fault.h:
common/status.h:
exchange/cmdline.h:
