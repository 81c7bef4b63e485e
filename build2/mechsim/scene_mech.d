build2/mechsim/scene_mech.o: mechsim/scene_mech.c mechsim/model.h \
 common/scene.h common/mesh.h common/scene.h mechsim/ms_internal.h \
 common/fault.h mechsim/element.h mechsim/mat_ops.h mechsim/mat_elastic.h \
 mechsim/history.h common/mesh_file.h common/mesh.h common/status.h \
 common/sparse.h common/fault.h
mechsim/model.h:
common/scene.h:
common/mesh.h:
common/scene.h:
mechsim/ms_internal.h:
common/fault.h:
mechsim/element.h:
mechsim/mat_ops.h:
mechsim/mat_elastic.h:
mechsim/history.h:
common/mesh_file.h:
common/mesh.h:
common/status.h:
common/sparse.h:
common/fault.h:
