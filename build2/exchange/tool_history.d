build2/exchange/tool_history.o: exchange/tool_history.c exchange/tool.h \
 exchange/fields.h exchange/reader.h exchange/header.h exchange/schema.h \
 exchange/runpath.h exchange/series.h common/fsutil.h common/fault.h \
 exchange/mesh.h common/status.h
exchange/tool.h:
exchange/fields.h:
exchange/reader.h:
exchange/header.h:
exchange/schema.h:
exchange/runpath.h:
exchange/series.h:
common/fsutil.h:
common/fault.h:
exchange/mesh.h:
common/status.h:
