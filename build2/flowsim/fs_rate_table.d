build2/flowsim/fs_rate_table.o: flowsim/fs_rate_table.c \
 flowsim/fs_rate_table.h
flowsim/fs_rate_table.h:
