build2/tests/flowsim/test_fs_jacobian.o: tests/flowsim/test_fs_jacobian.c \
 tests/testlib.h flowsim/fs_sim.h flowsim/fs_model.h common/mesh.h \
 common/scene.h common/scene.h common/sparse.h common/fault.h \
 flowsim/prop_hydrate_clap.h flowsim/fs_state.h flowsim/fs_props.h \
 common/status.h
tests/testlib.h:
flowsim/fs_sim.h:
flowsim/fs_model.h:
common/mesh.h:
common/scene.h:
common/scene.h:
common/sparse.h:
common/fault.h:
flowsim/prop_hydrate_clap.h:
flowsim/fs_state.h:
flowsim/fs_props.h:
common/status.h:
