build2/flowsim/fs_initial.o: flowsim/fs_initial.c flowsim/fs_initial.h \
 flowsim/fs_model.h common/mesh.h common/scene.h common/scene.h \
 common/sparse.h common/fault.h flowsim/prop_hydrate_clap.h \
 flowsim/fs_state.h flowsim/fs_props.h common/status.h
flowsim/fs_initial.h:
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
