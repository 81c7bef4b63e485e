build2/mechsim/model.o: mechsim/model.c mechsim/model.h common/scene.h \
 common/mesh.h common/scene.h mechsim/ms_internal.h common/fault.h \
 mechsim/element.h mechsim/mat_ops.h common/status.h common/hugepage.h
mechsim/model.h:
common/scene.h:
common/mesh.h:
common/scene.h:
mechsim/ms_internal.h:
common/fault.h:
mechsim/element.h:
mechsim/mat_ops.h:
common/status.h:
common/hugepage.h:
