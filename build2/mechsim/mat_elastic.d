build2/mechsim/mat_elastic.o: mechsim/mat_elastic.c mechsim/mat_elastic.h \
 common/status.h
mechsim/mat_elastic.h:
common/status.h:
