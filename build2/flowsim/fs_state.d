build2/flowsim/fs_state.o: flowsim/fs_state.c flowsim/fs_state.h \
 flowsim/fs_model.h common/mesh.h common/scene.h common/scene.h \
 common/sparse.h common/fault.h flowsim/prop_hydrate_clap.h \
 flowsim/fs_props.h flowsim/prop_const.h flowsim/prop_porosity.h \
 common/status.h
flowsim/fs_state.h:
flowsim/fs_model.h:
common/mesh.h:
common/scene.h:
common/scene.h:
common/sparse.h:
common/fault.h:
flowsim/prop_hydrate_clap.h:
flowsim/fs_props.h:
flowsim/prop_const.h:
flowsim/prop_porosity.h:
common/status.h:
