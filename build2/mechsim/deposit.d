build2/mechsim/deposit.o: mechsim/deposit.c mechsim/deposit.h \
 common/fsutil.h common/fault.h mechsim/model.h common/scene.h \
 common/mesh.h common/scene.h mechsim/ms_internal.h common/fault.h \
 mechsim/element.h mechsim/mat_ops.h mechsim/mat_mohr_coulomb.h \
 common/status.h
mechsim/deposit.h:
common/fsutil.h:
common/fault.h:
mechsim/model.h:
common/scene.h:
common/mesh.h:
common/scene.h:
mechsim/ms_internal.h:
common/fault.h:
mechsim/element.h:
mechsim/mat_ops.h:
mechsim/mat_mohr_coulomb.h:
common/status.h:
