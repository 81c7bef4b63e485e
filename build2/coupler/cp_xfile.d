build2/coupler/cp_xfile.o: coupler/cp_xfile.c coupler/cp_xfile.h \
 exchange/header.h exchange/schema.h exchange/fields.h exchange/xblock.h \
 common/fsutil.h common/fault.h common/status.h exchange/reader.h
coupler/cp_xfile.h:
exchange/header.h:
exchange/schema.h:
exchange/fields.h:
exchange/xblock.h:
common/fsutil.h:
common/fault.h:
common/status.h:
exchange/reader.h:
