build2/exchange/main.o: exchange/main.c exchange/tool.h common/version.h
exchange/tool.h:
common/version.h:
