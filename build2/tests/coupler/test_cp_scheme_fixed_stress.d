build2/tests/coupler/test_cp_scheme_fixed_stress.o: \
 tests/coupler/test_cp_scheme_fixed_stress.c tests/testlib.h \
 tests/mechsim/test_ms_util.h mechsim/model.h common/scene.h \
 common/mesh.h common/scene.h common/status.h mechsim/coupling.h
tests/testlib.h:
tests/mechsim/test_ms_util.h:
mechsim/model.h:
common/scene.h:
common/mesh.h:
common/scene.h:
common/status.h:
mechsim/coupling.h:
