build2/tests/mechsim/test_ms_reuse.o: tests/mechsim/test_ms_reuse.c \
 tests/testlib.h tests/mechsim/test_ms_util.h mechsim/model.h \
 common/scene.h common/mesh.h common/scene.h common/status.h \
 mechsim/solve.h
tests/testlib.h:
tests/mechsim/test_ms_util.h:
mechsim/model.h:
common/scene.h:
common/mesh.h:
common/scene.h:
common/status.h:
mechsim/solve.h:
