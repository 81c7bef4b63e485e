build2/flowsim/prop_hydrate_clap.o: flowsim/prop_hydrate_clap.c \
 flowsim/prop_hydrate_clap.h common/status.h
flowsim/prop_hydrate_clap.h:
common/status.h:
