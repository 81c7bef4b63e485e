build2/flowsim/prop_methane_grid.o: flowsim/prop_methane_grid.c \
 flowsim/prop_methane_tab.h flowsim/prop_methane.h
flowsim/prop_methane_tab.h:
flowsim/prop_methane.h:
