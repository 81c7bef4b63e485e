build2/mechsim/mat_ops.o: mechsim/mat_ops.c mechsim/mat_ops.h \
 common/scene.h mechsim/mat_hydrate.h mechsim/mat_mohr_coulomb.h \
 common/status.h
mechsim/mat_ops.h:
common/scene.h:
mechsim/mat_hydrate.h:
mechsim/mat_mohr_coulomb.h:
common/status.h:
