build2/mechsim/mat_ops_mc.o: mechsim/mat_ops_mc.c mechsim/mat_ops.h \
 common/scene.h mechsim/mat_elastic.h mechsim/mat_mohr_coulomb.h \
 mechsim/mat_tensor.h common/status.h
mechsim/mat_ops.h:
common/scene.h:
mechsim/mat_elastic.h:
mechsim/mat_mohr_coulomb.h:
mechsim/mat_tensor.h:
common/status.h:
