build2/coupler/cp_scheme.o: coupler/cp_scheme.c coupler/cp_scheme.h \
 coupler/cp_accel.h coupler/cp_config.h common/scene.h common/status.h
coupler/cp_scheme.h:
coupler/cp_accel.h:
coupler/cp_config.h:
common/scene.h:
common/status.h:
