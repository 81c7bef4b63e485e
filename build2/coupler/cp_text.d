build2/coupler/cp_text.o: coupler/cp_text.c coupler/cp_text.h
coupler/cp_text.h:
