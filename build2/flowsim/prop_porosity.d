build2/flowsim/prop_porosity.o: flowsim/prop_porosity.c \
 flowsim/prop_porosity.h
flowsim/prop_porosity.h:
