build2/common/exact.o: common/exact.c common/exact.h common/status.h
common/exact.h:
common/status.h:
