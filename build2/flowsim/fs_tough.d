build2/flowsim/fs_tough.o: flowsim/fs_tough.c flowsim/fs_tough.h \
 flowsim/fs_initial.h flowsim/fs_model.h common/mesh.h common/scene.h \
 common/scene.h common/sparse.h common/fault.h \
 flowsim/prop_hydrate_clap.h flowsim/fs_state.h common/fsutil.h \
 common/status.h common/tough_mesh.h common/mesh.h
flowsim/fs_tough.h:
flowsim/fs_initial.h:
flowsim/fs_model.h:
common/mesh.h:
common/scene.h:
common/scene.h:
common/sparse.h:
common/fault.h:
flowsim/prop_hydrate_clap.h:
flowsim/fs_state.h:
common/fsutil.h:
common/status.h:
common/tough_mesh.h:
common/mesh.h:
