build2/mechsim/wellbore.o: mechsim/wellbore.c mechsim/wellbore.h \
 mechsim/ms_internal.h common/fault.h common/mesh.h common/scene.h \
 mechsim/element.h mechsim/mat_ops.h common/scene.h
mechsim/wellbore.h:
mechsim/ms_internal.h:
common/fault.h:
common/mesh.h:
common/scene.h:
mechsim/element.h:
mechsim/mat_ops.h:
common/scene.h:
