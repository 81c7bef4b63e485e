build2/mechsim/element.o: mechsim/element.c mechsim/element.h \
 common/status.h
mechsim/element.h:
common/status.h:
