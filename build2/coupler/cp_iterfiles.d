build2/coupler/cp_iterfiles.o: coupler/cp_iterfiles.c \
 coupler/cp_iterfiles.h common/status.h exchange/runpath.h
coupler/cp_iterfiles.h:
common/status.h:
exchange/runpath.h:
