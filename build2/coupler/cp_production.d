build2/coupler/cp_production.o: coupler/cp_production.c \
 coupler/cp_production.h coupler/cp_config.h common/scene.h \
 coupler/cp_accel.h coupler/cp_rundir.h common/fsutil.h common/fault.h \
 common/json.h common/fsutil.h exchange/summary.h common/status.h
coupler/cp_production.h:
coupler/cp_config.h:
common/scene.h:
coupler/cp_accel.h:
coupler/cp_rundir.h:
common/fsutil.h:
common/fault.h:
common/json.h:
common/fsutil.h:
exchange/summary.h:
common/status.h:
