build2/tests/flowsim/test_prop_hydrate_clap.o: \
 tests/flowsim/test_prop_hydrate_clap.c tests/testlib.h \
 flowsim/fs_props.h flowsim/fs_model.h common/mesh.h common/scene.h \
 common/scene.h common/sparse.h common/fault.h \
 flowsim/prop_hydrate_clap.h flowsim/fs_model.h flowsim/prop_hydrate_eq.h \
 flowsim/prop_ice.h flowsim/prop_const.h common/status.h
tests/testlib.h:
flowsim/fs_props.h:
flowsim/fs_model.h:
common/mesh.h:
common/scene.h:
common/scene.h:
common/sparse.h:
common/fault.h:
flowsim/prop_hydrate_clap.h:
flowsim/fs_model.h:
flowsim/prop_hydrate_eq.h:
flowsim/prop_ice.h:
flowsim/prop_const.h:
common/status.h:
