build2/mechsim/summary.o: mechsim/summary.c mechsim/summary.h \
 mechsim/model.h common/scene.h common/mesh.h common/scene.h \
 common/fsutil.h common/fault.h mechsim/ms_internal.h common/fault.h \
 mechsim/element.h mechsim/mat_ops.h mechsim/history.h \
 mechsim/mat_mohr_coulomb.h mechsim/deposit.h common/json.h \
 common/fsutil.h common/status.h common/version.h exchange/summary.h
mechsim/summary.h:
mechsim/model.h:
common/scene.h:
common/mesh.h:
common/scene.h:
common/fsutil.h:
common/fault.h:
mechsim/ms_internal.h:
common/fault.h:
mechsim/element.h:
mechsim/mat_ops.h:
mechsim/history.h:
mechsim/mat_mohr_coulomb.h:
mechsim/deposit.h:
common/json.h:
common/fsutil.h:
common/status.h:
common/version.h:
exchange/summary.h:
