build2/exchange/tool_check.o: exchange/tool_check.c exchange/tool.h \
 exchange/check.h exchange/mesh.h common/fsutil.h common/fault.h \
 exchange/header.h exchange/schema.h exchange/fields.h exchange/reader.h \
 exchange/runpath.h exchange/sav.h common/json.h common/fsutil.h \
 common/status.h
exchange/tool.h:
exchange/check.h:
exchange/mesh.h:
common/fsutil.h:
common/fault.h:
exchange/header.h:
exchange/schema.h:
exchange/fields.h:
exchange/reader.h:
exchange/runpath.h:
exchange/sav.h:
common/json.h:
common/fsutil.h:
common/status.h:
