build2/coupler/cp_summary.o: coupler/cp_summary.c coupler/cp_summary.h \
 coupler/cp_config.h common/scene.h coupler/cp_accel.h \
 coupler/cp_rundir.h common/fsutil.h common/fault.h common/json.h \
 common/fsutil.h coupler/cp_production.h exchange/summary.h \
 common/status.h common/version.h
coupler/cp_summary.h:
coupler/cp_config.h:
common/scene.h:
coupler/cp_accel.h:
coupler/cp_rundir.h:
common/fsutil.h:
common/fault.h:
common/json.h:
common/fsutil.h:
coupler/cp_production.h:
exchange/summary.h:
common/status.h:
common/version.h:
