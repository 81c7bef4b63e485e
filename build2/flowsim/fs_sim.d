build2/flowsim/fs_sim.o: flowsim/fs_sim.c flowsim/fs_sim.h \
 flowsim/fs_model.h common/mesh.h common/scene.h common/scene.h \
 common/sparse.h common/fault.h flowsim/prop_hydrate_clap.h \
 flowsim/fs_state.h flowsim/fs_props.h flowsim/fs_initial.h \
 flowsim/fs_well.h flowsim/fs_rate_table.h common/fsutil.h \
 common/status.h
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
flowsim/fs_initial.h:
flowsim/fs_well.h:
flowsim/fs_rate_table.h:
common/fsutil.h:
common/status.h:
