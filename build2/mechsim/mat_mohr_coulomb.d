build2/mechsim/mat_mohr_coulomb.o: mechsim/mat_mohr_coulomb.c \
 mechsim/mat_mohr_coulomb.h mechsim/mat_elastic.h mechsim/mat_tensor.h \
 common/status.h
mechsim/mat_mohr_coulomb.h:
mechsim/mat_elastic.h:
mechsim/mat_tensor.h:
common/status.h:
