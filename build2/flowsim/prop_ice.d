build2/flowsim/prop_ice.o: flowsim/prop_ice.c flowsim/prop_ice.h \
 flowsim/prop_const.h flowsim/prop_water.h common/status.h
flowsim/prop_ice.h:
flowsim/prop_const.h:
flowsim/prop_water.h:
common/status.h:
