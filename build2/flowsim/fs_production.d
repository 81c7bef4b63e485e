build2/flowsim/fs_production.o: flowsim/fs_production.c \
 flowsim/fs_production.h common/json.h common/fsutil.h common/fault.h \
 flowsim/fs_sim.h flowsim/fs_model.h common/mesh.h common/scene.h \
 common/scene.h common/sparse.h flowsim/prop_hydrate_clap.h \
 flowsim/fs_state.h exchange/summary.h flowsim/fs_props.h \
 flowsim/fs_well.h common/status.h
flowsim/fs_production.h:
common/json.h:
common/fsutil.h:
common/fault.h:
flowsim/fs_sim.h:
flowsim/fs_model.h:
common/mesh.h:
common/scene.h:
common/scene.h:
common/sparse.h:
flowsim/prop_hydrate_clap.h:
flowsim/fs_state.h:
exchange/summary.h:
flowsim/fs_props.h:
flowsim/fs_well.h:
common/status.h:
