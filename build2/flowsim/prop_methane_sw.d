build2/flowsim/prop_methane_sw.o: flowsim/prop_methane_sw.c \
 flowsim/prop_methane_sw.h flowsim/prop_methane.h flowsim/prop_const.h \
 common/status.h
flowsim/prop_methane_sw.h:
flowsim/prop_methane.h:
flowsim/prop_const.h:
common/status.h:
