build2/coupler/main.o: coupler/main.c coupler/cp_check.h \
 coupler/cp_config.h common/scene.h coupler/cp_accel.h coupler/cp_proc.h \
 coupler/cp_run.h coupler/cp_study.h common/status.h common/version.h
coupler/cp_check.h:
coupler/cp_config.h:
common/scene.h:
coupler/cp_accel.h:
coupler/cp_proc.h:
coupler/cp_run.h:
coupler/cp_study.h:
common/status.h:
common/version.h:
