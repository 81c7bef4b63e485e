build2/mechsim/coupling.o: mechsim/coupling.c mechsim/coupling.h \
 mechsim/model.h common/scene.h common/mesh.h common/scene.h \
 mechsim/ms_internal.h common/fault.h mechsim/element.h mechsim/mat_ops.h \
 mechsim/mat_poro.h common/status.h
mechsim/coupling.h:
mechsim/model.h:
common/scene.h:
common/mesh.h:
common/scene.h:
mechsim/ms_internal.h:
common/fault.h:
mechsim/element.h:
mechsim/mat_ops.h:
mechsim/mat_poro.h:
common/status.h:
