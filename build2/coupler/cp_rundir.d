build2/coupler/cp_rundir.o: coupler/cp_rundir.c coupler/cp_text.h \
 coupler/cp_rundir.h coupler/cp_config.h common/scene.h \
 coupler/cp_accel.h common/fsutil.h common/fault.h common/json.h \
 common/fsutil.h common/status.h common/version.h exchange/runpath.h
coupler/cp_text.h:
coupler/cp_rundir.h:
coupler/cp_config.h:
common/scene.h:
coupler/cp_accel.h:
common/fsutil.h:
common/fault.h:
common/json.h:
common/fsutil.h:
common/status.h:
common/version.h:
exchange/runpath.h:
