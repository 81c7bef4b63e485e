build2/tests/mechsim/test_ms_elastic.o: tests/mechsim/test_ms_elastic.c \
 tests/testlib.h tests/mechsim/test_ms_util.h mechsim/model.h \
 common/scene.h common/mesh.h common/scene.h common/status.h \
 mechsim/element.h
tests/testlib.h:
tests/mechsim/test_ms_util.h:
mechsim/model.h:
common/scene.h:
common/mesh.h:
common/scene.h:
common/status.h:
mechsim/element.h:
