build2/flowsim/fs_props.o: flowsim/fs_props.c flowsim/fs_props.h \
 flowsim/fs_model.h common/mesh.h common/scene.h common/scene.h \
 common/sparse.h common/fault.h flowsim/prop_hydrate_clap.h \
 flowsim/prop_capillary.h flowsim/prop_const.h \
 flowsim/prop_conductivity.h flowsim/prop_hydrate_clap.h \
 flowsim/prop_hydrate_eq.h flowsim/prop_ice.h flowsim/prop_methane.h \
 flowsim/prop_methane_sw.h flowsim/prop_methane.h \
 flowsim/prop_methane_tab.h flowsim/prop_porosity.h \
 flowsim/prop_relperm.h flowsim/prop_solubility.h flowsim/prop_water.h \
 common/status.h
flowsim/fs_props.h:
flowsim/fs_model.h:
common/mesh.h:
common/scene.h:
common/scene.h:
common/sparse.h:
common/fault.h:
flowsim/prop_hydrate_clap.h:
flowsim/prop_capillary.h:
flowsim/prop_const.h:
flowsim/prop_conductivity.h:
flowsim/prop_hydrate_clap.h:
flowsim/prop_hydrate_eq.h:
flowsim/prop_ice.h:
flowsim/prop_methane.h:
flowsim/prop_methane_sw.h:
flowsim/prop_methane.h:
flowsim/prop_methane_tab.h:
flowsim/prop_porosity.h:
flowsim/prop_relperm.h:
flowsim/prop_solubility.h:
flowsim/prop_water.h:
common/status.h:
