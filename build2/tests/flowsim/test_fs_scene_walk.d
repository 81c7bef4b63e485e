build2/tests/flowsim/test_fs_scene_walk.o: \
 tests/flowsim/test_fs_scene_walk.c tests/testlib.h common/scene.h \
 common/status.h coupler/cp_config.h coupler/cp_accel.h \
 flowsim/fs_model.h common/mesh.h common/scene.h common/sparse.h \
 common/fault.h flowsim/prop_hydrate_clap.h flowsim/fs_reference.h \
 flowsim/fs_output.h flowsim/fs_sim.h flowsim/fs_model.h \
 flowsim/fs_state.h common/fsutil.h common/json.h common/fsutil.h \
 flowsim/fs_production.h mechsim/model.h
tests/testlib.h:
common/scene.h:
common/status.h:
coupler/cp_config.h:
coupler/cp_accel.h:
flowsim/fs_model.h:
common/mesh.h:
common/scene.h:
common/sparse.h:
common/fault.h:
flowsim/prop_hydrate_clap.h:
flowsim/fs_reference.h:
flowsim/fs_output.h:
flowsim/fs_sim.h:
flowsim/fs_model.h:
flowsim/fs_state.h:
common/fsutil.h:
common/json.h:
common/fsutil.h:
flowsim/fs_production.h:
mechsim/model.h:
