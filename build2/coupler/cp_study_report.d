build2/coupler/cp_study_report.o: coupler/cp_study_report.c \
 coupler/cp_text.h coupler/cp_study_report.h coupler/cp_proc.h \
 common/status.h
coupler/cp_text.h:
coupler/cp_study_report.h:
coupler/cp_proc.h:
common/status.h:
