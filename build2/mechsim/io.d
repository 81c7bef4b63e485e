build2/mechsim/io.o: mechsim/io.c mechsim/io.h mechsim/model.h \
 common/scene.h common/mesh.h common/scene.h common/fsutil.h \
 common/fault.h exchange/xblock.h exchange/fields.h exchange/header.h \
 exchange/schema.h mechsim/ms_internal.h common/fault.h mechsim/element.h \
 mechsim/mat_ops.h mechsim/coupling.h mechsim/deposit.h exchange/mesh.h \
 exchange/reader.h exchange/series.h exchange/writer.h exchange/xdmf.h \
 common/status.h common/version.h
mechsim/io.h:
mechsim/model.h:
common/scene.h:
common/mesh.h:
common/scene.h:
common/fsutil.h:
common/fault.h:
exchange/xblock.h:
exchange/fields.h:
exchange/header.h:
exchange/schema.h:
mechsim/ms_internal.h:
common/fault.h:
mechsim/element.h:
mechsim/mat_ops.h:
mechsim/coupling.h:
mechsim/deposit.h:
exchange/mesh.h:
exchange/reader.h:
exchange/series.h:
exchange/writer.h:
exchange/xdmf.h:
common/status.h:
common/version.h:
