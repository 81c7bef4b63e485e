build2/mechsim/mat_tensor.o: mechsim/mat_tensor.c mechsim/mat_tensor.h \
 common/status.h
mechsim/mat_tensor.h:
common/status.h:
