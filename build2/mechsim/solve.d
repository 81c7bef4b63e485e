build2/mechsim/solve.o: mechsim/solve.c mechsim/solve.h mechsim/model.h \
 common/scene.h common/mesh.h common/scene.h mechsim/ms_internal.h \
 common/fault.h mechsim/element.h mechsim/mat_ops.h mechsim/wellbore.h \
 mechsim/coupling.h mechsim/mat_elastic.h mechsim/mat_mohr_coulomb.h \
 common/sparse.h common/fault.h common/status.h common/fsutil.h \
 common/hugepage.h
mechsim/solve.h:
mechsim/model.h:
common/scene.h:
common/mesh.h:
common/scene.h:
mechsim/ms_internal.h:
common/fault.h:
mechsim/element.h:
mechsim/mat_ops.h:
mechsim/wellbore.h:
mechsim/coupling.h:
mechsim/mat_elastic.h:
mechsim/mat_mohr_coulomb.h:
common/sparse.h:
common/fault.h:
common/status.h:
common/fsutil.h:
common/hugepage.h:
