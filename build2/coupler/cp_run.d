build2/coupler/cp_run.o: coupler/cp_run.c coupler/cp_text.h \
 coupler/cp_run.h coupler/cp_config.h common/scene.h coupler/cp_accel.h \
 coupler/cp_iterfiles.h coupler/cp_production.h coupler/cp_rundir.h \
 common/fsutil.h common/fault.h common/json.h common/fsutil.h \
 exchange/summary.h coupler/cp_protocol.h exchange/xblock.h \
 exchange/fields.h exchange/header.h exchange/schema.h \
 coupler/cp_scheme.h coupler/cp_summary.h coupler/cp_xfile.h \
 common/status.h common/version.h exchange/reader.h exchange/runpath.h \
 exchange/series.h exchange/mesh.h exchange/writer.h exchange/xdmf.h
coupler/cp_text.h:
coupler/cp_run.h:
coupler/cp_config.h:
common/scene.h:
coupler/cp_accel.h:
coupler/cp_iterfiles.h:
coupler/cp_production.h:
coupler/cp_rundir.h:
common/fsutil.h:
common/fault.h:
common/json.h:
common/fsutil.h:
exchange/summary.h:
coupler/cp_protocol.h:
exchange/xblock.h:
exchange/fields.h:
exchange/header.h:
exchange/schema.h:
coupler/cp_scheme.h:
coupler/cp_summary.h:
coupler/cp_xfile.h:
common/status.h:
common/version.h:
exchange/reader.h:
exchange/runpath.h:
exchange/series.h:
exchange/mesh.h:
exchange/writer.h:
exchange/xdmf.h:
