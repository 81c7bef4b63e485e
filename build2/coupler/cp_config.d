build2/coupler/cp_config.o: coupler/cp_config.c coupler/cp_config.h \
 common/scene.h coupler/cp_accel.h common/mesh.h common/scene.h \
 common/mesh_file.h common/mesh.h common/status.h common/version.h \
 exchange/mesh.h common/fsutil.h common/fault.h exchange/header.h \
 exchange/schema.h exchange/fields.h exchange/summary.h common/json.h \
 common/fsutil.h
coupler/cp_config.h:
common/scene.h:
coupler/cp_accel.h:
common/mesh.h:
common/scene.h:
common/mesh_file.h:
common/mesh.h:
common/status.h:
common/version.h:
exchange/mesh.h:
common/fsutil.h:
common/fault.h:
exchange/header.h:
exchange/schema.h:
exchange/fields.h:
exchange/summary.h:
common/json.h:
common/fsutil.h:
