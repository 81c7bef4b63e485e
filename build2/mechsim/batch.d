build2/mechsim/batch.o: mechsim/batch.c mechsim/batch.h mechsim/model.h \
 common/scene.h common/mesh.h common/scene.h mechsim/solve.h \
 common/fsutil.h common/fault.h exchange/xblock.h exchange/fields.h \
 exchange/header.h exchange/schema.h mechsim/history.h mechsim/sav.h \
 mechsim/io.h common/status.h
mechsim/batch.h:
mechsim/model.h:
common/scene.h:
common/mesh.h:
common/scene.h:
mechsim/solve.h:
common/fsutil.h:
common/fault.h:
exchange/xblock.h:
exchange/fields.h:
exchange/header.h:
exchange/schema.h:
mechsim/history.h:
mechsim/sav.h:
mechsim/io.h:
common/status.h:
