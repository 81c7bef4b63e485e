build2/tests/mechsim/test_ms_mat_ops.o: tests/mechsim/test_ms_mat_ops.c \
 tests/testlib.h tests/mechsim/test_ms_util.h mechsim/model.h \
 common/scene.h common/mesh.h common/scene.h common/status.h \
 mechsim/mat_ops.h mechsim/mat_elastic.h
tests/testlib.h:
tests/mechsim/test_ms_util.h:
mechsim/model.h:
common/scene.h:
common/mesh.h:
common/scene.h:
common/status.h:
mechsim/mat_ops.h:
mechsim/mat_elastic.h:
