build2/flowsim/fs_couple.o: flowsim/fs_couple.c flowsim/fs_couple.h \
 flowsim/fs_sim.h flowsim/fs_model.h common/mesh.h common/scene.h \
 common/scene.h common/sparse.h common/fault.h \
 flowsim/prop_hydrate_clap.h flowsim/fs_state.h common/fsutil.h \
 exchange/xblock.h exchange/fields.h exchange/header.h exchange/schema.h \
 common/status.h common/version.h
flowsim/fs_couple.h:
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
exchange/xblock.h:
exchange/fields.h:
exchange/header.h:
exchange/schema.h:
common/status.h:
common/version.h:
