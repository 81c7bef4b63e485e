build2/coupler/cp_study.o: coupler/cp_study.c coupler/cp_text.h \
 coupler/cp_study.h coupler/cp_study_report.h coupler/cp_mandel.h \
 common/exact.h coupler/cp_proc.h common/fsutil.h common/fault.h \
 common/json.h common/fsutil.h common/status.h exchange/reader.h \
 exchange/header.h exchange/schema.h exchange/fields.h exchange/runpath.h
coupler/cp_text.h:
coupler/cp_study.h:
coupler/cp_study_report.h:
coupler/cp_mandel.h:
common/exact.h:
coupler/cp_proc.h:
common/fsutil.h:
common/fault.h:
common/json.h:
common/fsutil.h:
common/status.h:
exchange/reader.h:
exchange/header.h:
exchange/schema.h:
exchange/fields.h:
exchange/runpath.h:
