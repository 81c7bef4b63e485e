build2/tests/common/test_scene.o: tests/common/test_scene.c \
 tests/testlib.h common/scene.h common/status.h
tests/testlib.h:
common/scene.h:
common/status.h:
