build2/coupler/cp_accel.o: coupler/cp_accel.c coupler/cp_accel.h \
 common/status.h
coupler/cp_accel.h:
common/status.h:
