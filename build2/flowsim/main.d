build2/flowsim/main.o: flowsim/main.c flowsim/fs_couple.h \
 flowsim/fs_sim.h flowsim/fs_model.h common/mesh.h common/scene.h \
 common/scene.h common/sparse.h common/fault.h \
 flowsim/prop_hydrate_clap.h flowsim/fs_state.h common/fsutil.h \
 exchange/xblock.h exchange/fields.h exchange/header.h exchange/schema.h \
 flowsim/fs_output.h common/json.h common/fsutil.h \
 flowsim/fs_production.h flowsim/fs_reference.h flowsim/fs_restart.h \
 common/hugepage.h common/status.h common/version.h exchange/cmdline.h \
 exchange/summary.h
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
flowsim/fs_output.h:
common/json.h:
common/fsutil.h:
flowsim/fs_production.h:
flowsim/fs_reference.h:
flowsim/fs_restart.h:
common/hugepage.h:
common/status.h:
common/version.h:
exchange/cmdline.h:
exchange/summary.h:
