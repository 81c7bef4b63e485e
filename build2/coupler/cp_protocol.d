build2/coupler/cp_protocol.o: coupler/cp_protocol.c coupler/cp_text.h \
 coupler/cp_protocol.h coupler/cp_config.h common/scene.h \
 coupler/cp_accel.h coupler/cp_rundir.h common/fsutil.h common/fault.h \
 common/json.h common/fsutil.h exchange/summary.h exchange/xblock.h \
 exchange/fields.h exchange/header.h exchange/schema.h coupler/cp_proc.h \
 common/status.h exchange/cmdline.h
coupler/cp_text.h:
coupler/cp_protocol.h:
coupler/cp_config.h:
common/scene.h:
coupler/cp_accel.h:
coupler/cp_rundir.h:
common/fsutil.h:
common/fault.h:
common/json.h:
common/fsutil.h:
exchange/summary.h:
exchange/xblock.h:
exchange/fields.h:
exchange/header.h:
exchange/schema.h:
coupler/cp_proc.h:
common/status.h:
exchange/cmdline.h:
