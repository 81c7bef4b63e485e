build2/tests/coupler/test_cp_scheme.o: tests/coupler/test_cp_scheme.c \
 tests/testlib.h coupler/cp_scheme.h coupler/cp_accel.h \
 coupler/cp_config.h common/scene.h
tests/testlib.h:
coupler/cp_scheme.h:
coupler/cp_accel.h:
coupler/cp_config.h:
common/scene.h:
