build2/common/fault.o: common/fault.c common/fault.h
common/fault.h:
