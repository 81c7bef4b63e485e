build2/flowsim/fs_reference.o: flowsim/fs_reference.c \
 flowsim/fs_reference.h flowsim/fs_output.h flowsim/fs_sim.h \
 flowsim/fs_model.h common/mesh.h common/scene.h common/scene.h \
 common/sparse.h common/fault.h flowsim/prop_hydrate_clap.h \
 flowsim/fs_state.h common/fsutil.h common/json.h common/fsutil.h \
 flowsim/fs_production.h flowsim/fs_props.h common/exact.h \
 common/status.h
flowsim/fs_reference.h:
flowsim/fs_output.h:
flowsim/fs_sim.h:
flowsim/fs_model.h:
common/mesh.h:
common/scene.h:
common/scene.h:
common/sparse.h:
common/fault.h:
flowsim/prop_hydrate_clap.h:
flowsim/fs_state.h:
common/fsutil.h:
common/json.h:
common/fsutil.h:
flowsim/fs_production.h:
flowsim/fs_props.h:
common/exact.h:
common/status.h:
