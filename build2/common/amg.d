build2/common/amg.o: common/amg.c common/amg.h common/status.h
common/amg.h:
common/status.h:
