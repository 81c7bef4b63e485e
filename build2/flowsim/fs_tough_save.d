build2/flowsim/fs_tough_save.o: flowsim/fs_tough_save.c \
 flowsim/fs_tough_save.h flowsim/fs_sim.h flowsim/fs_model.h \
 common/mesh.h common/scene.h common/scene.h common/sparse.h \
 common/fault.h flowsim/prop_hydrate_clap.h flowsim/fs_state.h \
 common/fsutil.h flowsim/fs_tough.h flowsim/fs_initial.h common/status.h
flowsim/fs_tough_save.h:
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
flowsim/fs_tough.h:
flowsim/fs_initial.h:
common/status.h:
