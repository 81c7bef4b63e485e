build2/flowsim/prop_solubility.o: flowsim/prop_solubility.c \
 flowsim/prop_solubility.h flowsim/prop_methane.h flowsim/prop_const.h \
 common/status.h
flowsim/prop_solubility.h:
flowsim/prop_methane.h:
flowsim/prop_const.h:
common/status.h:
