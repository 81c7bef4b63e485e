build2/flowsim/prop_water.o: flowsim/prop_water.c flowsim/prop_water.h \
 common/status.h
flowsim/prop_water.h:
common/status.h:
