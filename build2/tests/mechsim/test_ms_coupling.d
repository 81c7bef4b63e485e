build2/tests/mechsim/test_ms_coupling.o: tests/mechsim/test_ms_coupling.c \
 tests/testlib.h tests/mechsim/test_ms_util.h mechsim/model.h \
 common/scene.h common/mesh.h common/scene.h common/status.h \
 mechsim/coupling.h mechsim/mat_hydrate.h mechsim/mat_mohr_coulomb.h
tests/testlib.h:
tests/mechsim/test_ms_util.h:
mechsim/model.h:
common/scene.h:
common/mesh.h:
common/scene.h:
common/status.h:
mechsim/coupling.h:
mechsim/mat_hydrate.h:
mechsim/mat_mohr_coulomb.h:
