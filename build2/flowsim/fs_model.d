build2/flowsim/fs_model.o: flowsim/fs_model.c flowsim/fs_model.h \
 common/mesh.h common/scene.h common/scene.h common/sparse.h \
 common/fault.h flowsim/prop_hydrate_clap.h flowsim/fs_state.h \
 flowsim/fs_props.h flowsim/fs_initial.h flowsim/fs_well.h \
 flowsim/fs_tough.h common/mesh_file.h common/mesh.h common/status.h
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
flowsim/fs_tough.h:
common/mesh_file.h:
common/mesh.h:
common/status.h:
