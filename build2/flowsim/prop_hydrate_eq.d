build2/flowsim/prop_hydrate_eq.o: flowsim/prop_hydrate_eq.c \
 flowsim/prop_hydrate_eq.h flowsim/prop_const.h flowsim/prop_ice.h \
 common/status.h
flowsim/prop_hydrate_eq.h:
flowsim/prop_const.h:
flowsim/prop_ice.h:
common/status.h:
