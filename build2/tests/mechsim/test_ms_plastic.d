build2/tests/mechsim/test_ms_plastic.o: tests/mechsim/test_ms_plastic.c \
 tests/testlib.h tests/mechsim/test_ms_util.h mechsim/model.h \
 common/scene.h common/mesh.h common/scene.h common/status.h \
 mechsim/mat_mohr_coulomb.h mechsim/sav.h common/fsutil.h common/fault.h \
 common/exact.h
tests/testlib.h:
tests/mechsim/test_ms_util.h:
mechsim/model.h:
common/scene.h:
common/mesh.h:
common/scene.h:
common/status.h:
mechsim/mat_mohr_coulomb.h:
mechsim/sav.h:
common/fsutil.h:
common/fault.h:
common/exact.h:
