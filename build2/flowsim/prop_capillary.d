build2/flowsim/prop_capillary.o: flowsim/prop_capillary.c \
 flowsim/prop_capillary.h
flowsim/prop_capillary.h:
