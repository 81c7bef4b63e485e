build2/mechsim/mat_ops_elastic.o: mechsim/mat_ops_elastic.c \
 mechsim/mat_ops.h common/scene.h mechsim/mat_elastic.h \
 mechsim/mat_mohr_coulomb.h common/status.h
mechsim/mat_ops.h:
common/scene.h:
mechsim/mat_elastic.h:
mechsim/mat_mohr_coulomb.h:
common/status.h:
