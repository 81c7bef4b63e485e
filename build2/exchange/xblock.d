build2/exchange/xblock.o: exchange/xblock.c exchange/xblock.h \
 common/fsutil.h common/fault.h exchange/fields.h exchange/header.h \
 exchange/schema.h exchange/reader.h exchange/writer.h common/status.h
exchange/xblock.h:
common/fsutil.h:
common/fault.h:
exchange/fields.h:
exchange/header.h:
exchange/schema.h:
exchange/reader.h:
exchange/writer.h:
common/status.h:
