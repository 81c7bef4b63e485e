build2/common/sparse.o: common/sparse.c common/sparse.h common/fault.h \
 common/amg.h common/fsutil.h common/saamg.h common/status.h \
 /usr/include/suitesparse/klu.h /usr/include/suitesparse/amd.h \
 /usr/include/suitesparse/SuiteSparse_config.h \
 /usr/include/suitesparse/colamd.h /usr/include/suitesparse/btf.h \
 /usr/include/suitesparse/umfpack.h \
 /usr/include/suitesparse/umfpack_symbolic.h \
 /usr/include/suitesparse/umfpack_numeric.h \
 /usr/include/suitesparse/umfpack_solve.h \
 /usr/include/suitesparse/umfpack_free_symbolic.h \
 /usr/include/suitesparse/umfpack_free_numeric.h \
 /usr/include/suitesparse/umfpack_defaults.h \
 /usr/include/suitesparse/umfpack_qsymbolic.h \
 /usr/include/suitesparse/umfpack_wsolve.h \
 /usr/include/suitesparse/umfpack_triplet_to_col.h \
 /usr/include/suitesparse/umfpack_col_to_triplet.h \
 /usr/include/suitesparse/umfpack_transpose.h \
 /usr/include/suitesparse/umfpack_scale.h \
 /usr/include/suitesparse/umfpack_get_lunz.h \
 /usr/include/suitesparse/umfpack_get_numeric.h \
 /usr/include/suitesparse/umfpack_get_symbolic.h \
 /usr/include/suitesparse/umfpack_save_numeric.h \
 /usr/include/suitesparse/umfpack_load_numeric.h \
 /usr/include/suitesparse/umfpack_save_symbolic.h \
 /usr/include/suitesparse/umfpack_load_symbolic.h \
 /usr/include/suitesparse/umfpack_get_determinant.h \
 /usr/include/suitesparse/umfpack_report_status.h \
 /usr/include/suitesparse/umfpack_report_info.h \
 /usr/include/suitesparse/umfpack_report_control.h \
 /usr/include/suitesparse/umfpack_report_matrix.h \
 /usr/include/suitesparse/umfpack_report_triplet.h \
 /usr/include/suitesparse/umfpack_report_vector.h \
 /usr/include/suitesparse/umfpack_report_symbolic.h \
 /usr/include/suitesparse/umfpack_report_numeric.h \
 /usr/include/suitesparse/umfpack_report_perm.h \
 /usr/include/suitesparse/umfpack_timer.h \
 /usr/include/suitesparse/umfpack_tictoc.h \
 /usr/include/suitesparse/umfpack_global.h
common/sparse.h:
common/fault.h:
common/amg.h:
common/fsutil.h:
common/saamg.h:
common/status.h:
/usr/include/suitesparse/klu.h:
/usr/include/suitesparse/amd.h:
/usr/include/suitesparse/SuiteSparse_config.h:
/usr/include/suitesparse/colamd.h:
/usr/include/suitesparse/btf.h:
/usr/include/suitesparse/umfpack.h:
/usr/include/suitesparse/umfpack_symbolic.h:
/usr/include/suitesparse/umfpack_numeric.h:
/usr/include/suitesparse/umfpack_solve.h:
/usr/include/suitesparse/umfpack_free_symbolic.h:
/usr/include/suitesparse/umfpack_free_numeric.h:
/usr/include/suitesparse/umfpack_defaults.h:
/usr/include/suitesparse/umfpack_qsymbolic.h:
/usr/include/suitesparse/umfpack_wsolve.h:
/usr/include/suitesparse/umfpack_triplet_to_col.h:
/usr/include/suitesparse/umfpack_col_to_triplet.h:
/usr/include/suitesparse/umfpack_transpose.h:
/usr/include/suitesparse/umfpack_scale.h:
/usr/include/suitesparse/umfpack_get_lunz.h:
/usr/include/suitesparse/umfpack_get_numeric.h:
/usr/include/suitesparse/umfpack_get_symbolic.h:
/usr/include/suitesparse/umfpack_save_numeric.h:
/usr/include/suitesparse/umfpack_load_numeric.h:
/usr/include/suitesparse/umfpack_save_symbolic.h:
/usr/include/suitesparse/umfpack_load_symbolic.h:
/usr/include/suitesparse/umfpack_get_determinant.h:
/usr/include/suitesparse/umfpack_report_status.h:
/usr/include/suitesparse/umfpack_report_info.h:
/usr/include/suitesparse/umfpack_report_control.h:
/usr/include/suitesparse/umfpack_report_matrix.h:
/usr/include/suitesparse/umfpack_report_triplet.h:
/usr/include/suitesparse/umfpack_report_vector.h:
/usr/include/suitesparse/umfpack_report_symbolic.h:
/usr/include/suitesparse/umfpack_report_numeric.h:
/usr/include/suitesparse/umfpack_report_perm.h:
/usr/include/suitesparse/umfpack_timer.h:
/usr/include/suitesparse/umfpack_tictoc.h:
/usr/include/suitesparse/umfpack_global.h:
