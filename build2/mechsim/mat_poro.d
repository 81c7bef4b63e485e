build2/mechsim/mat_poro.o: mechsim/mat_poro.c mechsim/mat_poro.h \
 common/status.h
mechsim/mat_poro.h:
common/status.h:
