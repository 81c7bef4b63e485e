build2/exchange/schema.o: exchange/schema.c exchange/schema.h \
 exchange/fields.h common/status.h
exchange/schema.h:
exchange/fields.h:
common/status.h:
