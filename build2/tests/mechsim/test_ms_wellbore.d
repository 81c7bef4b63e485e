build2/tests/mechsim/test_ms_wellbore.o: tests/mechsim/test_ms_wellbore.c \
 tests/testlib.h tests/mechsim/test_ms_util.h mechsim/model.h \
 common/scene.h common/mesh.h common/scene.h common/status.h \
 mechsim/ms_internal.h common/fault.h mechsim/element.h mechsim/mat_ops.h \
 mechsim/wellbore.h mechsim/deposit.h common/fsutil.h common/fault.h \
 mechsim/mat_mohr_coulomb.h mechsim/sav.h common/exact.h
tests/testlib.h:
tests/mechsim/test_ms_util.h:
mechsim/model.h:
common/scene.h:
common/mesh.h:
common/scene.h:
common/status.h:
mechsim/ms_internal.h:
common/fault.h:
mechsim/element.h:
mechsim/mat_ops.h:
mechsim/wellbore.h:
mechsim/deposit.h:
common/fsutil.h:
common/fault.h:
mechsim/mat_mohr_coulomb.h:
mechsim/sav.h:
common/exact.h:
