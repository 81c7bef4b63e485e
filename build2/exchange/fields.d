build2/exchange/fields.o: exchange/fields.c exchange/fields.h \
 common/status.h
exchange/fields.h:
common/status.h:
