build2/flowsim/prop_methane_tab.o: flowsim/prop_methane_tab.c \
 flowsim/prop_methane_tab.h flowsim/prop_methane.h \
 flowsim/prop_methane_sw.h flowsim/prop_const.h common/status.h \
 flowsim/prop_methane_tab_data.h
flowsim/prop_methane_tab.h:
flowsim/prop_methane.h:
flowsim/prop_methane_sw.h:
flowsim/prop_const.h:
common/status.h:
flowsim/prop_methane_tab_data.h:
