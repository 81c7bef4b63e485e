build2/mechsim/mat_hydrate.o: mechsim/mat_hydrate.c mechsim/mat_hydrate.h \
 mechsim/mat_mohr_coulomb.h common/status.h
mechsim/mat_hydrate.h:
mechsim/mat_mohr_coulomb.h:
common/status.h:
