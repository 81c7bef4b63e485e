build2/flowsim/prop_methane.o: flowsim/prop_methane.c \
 flowsim/prop_methane.h flowsim/prop_const.h common/status.h
flowsim/prop_methane.h:
flowsim/prop_const.h:
common/status.h:
