build2/flowsim/prop_conductivity.o: flowsim/prop_conductivity.c \
 flowsim/prop_conductivity.h
flowsim/prop_conductivity.h:
