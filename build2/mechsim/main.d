build2/mechsim/main.o: mechsim/main.c mechsim/model.h common/scene.h \
 common/mesh.h common/scene.h mechsim/history.h mechsim/batch.h \
 mechsim/solve.h common/fsutil.h common/fault.h exchange/xblock.h \
 exchange/fields.h exchange/header.h exchange/schema.h mechsim/io.h \
 mechsim/sav.h mechsim/summary.h common/sparse.h common/status.h \
 common/hugepage.h common/version.h exchange/cmdline.h
mechsim/model.h:
common/scene.h:
common/mesh.h:
common/scene.h:
mechsim/history.h:
mechsim/batch.h:
mechsim/solve.h:
common/fsutil.h:
common/fault.h:
exchange/xblock.h:
exchange/fields.h:
exchange/header.h:
exchange/schema.h:
mechsim/io.h:
mechsim/sav.h:
mechsim/summary.h:
common/sparse.h:
common/status.h:
common/hugepage.h:
common/version.h:
exchange/cmdline.h:
