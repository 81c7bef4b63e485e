build2/exchange/cmdline.o: exchange/cmdline.c exchange/cmdline.h \
 common/status.h
exchange/cmdline.h:
common/status.h:
