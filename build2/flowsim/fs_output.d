build2/flowsim/fs_output.o: flowsim/fs_output.c flowsim/fs_output.h \
 flowsim/fs_sim.h flowsim/fs_model.h common/mesh.h common/scene.h \
 common/scene.h common/sparse.h common/fault.h \
 flowsim/prop_hydrate_clap.h flowsim/fs_state.h common/fsutil.h \
 common/json.h common/fsutil.h flowsim/fs_production.h \
 flowsim/fs_tough_save.h flowsim/fs_restart.h common/status.h \
 common/version.h exchange/header.h exchange/schema.h exchange/fields.h \
 exchange/mesh.h exchange/series.h exchange/summary.h exchange/xdmf.h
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
flowsim/fs_tough_save.h:
flowsim/fs_restart.h:
common/status.h:
common/version.h:
exchange/header.h:
exchange/schema.h:
exchange/fields.h:
exchange/mesh.h:
exchange/series.h:
exchange/summary.h:
exchange/xdmf.h:
