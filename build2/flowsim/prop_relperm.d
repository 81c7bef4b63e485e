build2/flowsim/prop_relperm.o: flowsim/prop_relperm.c \
 flowsim/prop_relperm.h
flowsim/prop_relperm.h:
