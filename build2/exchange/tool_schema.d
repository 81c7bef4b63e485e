build2/exchange/tool_schema.o: exchange/tool_schema.c exchange/tool.h \
 exchange/cmdline.h exchange/sav.h exchange/summary.h common/json.h \
 common/fsutil.h common/fault.h common/scene.h
exchange/tool.h:
exchange/cmdline.h:
exchange/sav.h:
exchange/summary.h:
common/json.h:
common/fsutil.h:
common/fault.h:
common/scene.h:
