build2/exchange/tool_xdmf.o: exchange/tool_xdmf.c exchange/tool.h \
 exchange/runpath.h exchange/xdmf.h common/fsutil.h common/fault.h \
 common/status.h
exchange/tool.h:
exchange/runpath.h:
exchange/xdmf.h:
common/fsutil.h:
common/fault.h:
common/status.h:
