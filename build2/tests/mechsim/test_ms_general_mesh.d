build2/tests/mechsim/test_ms_general_mesh.o: \
 tests/mechsim/test_ms_general_mesh.c tests/testlib.h \
 tests/mechsim/test_ms_util.h mechsim/model.h common/scene.h \
 common/mesh.h common/scene.h common/status.h mechsim/sav.h \
 common/fsutil.h common/fault.h exchange/sav.h
tests/testlib.h:
tests/mechsim/test_ms_util.h:
mechsim/model.h:
common/scene.h:
common/mesh.h:
common/scene.h:
common/status.h:
mechsim/sav.h:
common/fsutil.h:
common/fault.h:
exchange/sav.h:
