build2/coupler/cp_check.o: coupler/cp_check.c coupler/cp_check.h \
 coupler/cp_config.h common/scene.h coupler/cp_accel.h coupler/cp_proc.h \
 common/status.h
coupler/cp_check.h:
coupler/cp_config.h:
common/scene.h:
coupler/cp_accel.h:
coupler/cp_proc.h:
common/status.h:
