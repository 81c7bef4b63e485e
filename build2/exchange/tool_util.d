build2/exchange/tool_util.o: exchange/tool_util.c exchange/tool.h \
 common/status.h
exchange/tool.h:
common/status.h:
