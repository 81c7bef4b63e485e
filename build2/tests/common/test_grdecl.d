build2/tests/common/test_grdecl.o: tests/common/test_grdecl.c \
 tests/testlib.h common/grdecl.h common/mesh.h common/scene.h \
 common/status.h
tests/testlib.h:
common/grdecl.h:
common/mesh.h:
common/scene.h:
common/status.h:
