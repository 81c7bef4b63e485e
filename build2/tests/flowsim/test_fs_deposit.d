build2/tests/flowsim/test_fs_deposit.o: tests/flowsim/test_fs_deposit.c \
 tests/testlib.h tests/flowsim/test_fs_util.h flowsim/fs_model.h \
 common/mesh.h common/scene.h common/scene.h common/sparse.h \
 common/fault.h flowsim/prop_hydrate_clap.h flowsim/fs_props.h \
 flowsim/fs_model.h flowsim/fs_sim.h flowsim/fs_state.h common/status.h
tests/testlib.h:
tests/flowsim/test_fs_util.h:
flowsim/fs_model.h:
common/mesh.h:
common/scene.h:
common/scene.h:
common/sparse.h:
common/fault.h:
flowsim/prop_hydrate_clap.h:
flowsim/fs_props.h:
flowsim/fs_model.h:
flowsim/fs_sim.h:
flowsim/fs_state.h:
common/status.h:
