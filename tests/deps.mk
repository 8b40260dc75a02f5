# NAME_DEPS: sources linked into tests/test_NAME besides the test itself (one line per test).
filter_DEPS = src/kin/filter.c
gapfill_DEPS =
cardan_DEPS = src/kin/cardan.c
frames_DEPS = src/kin/frames.c
ghjc_DEPS = src/kin/frames.c
pose_DEPS = src/kin/frames.c src/kin/cardan.c src/kin/ghjc.c
c3d_write_DEPS = importers/c3d_write.c importers/c3d.c
csv_in_DEPS = importers/csv_in.c
names_DEPS = importers/names.c importers/csv_in.c
deriv_DEPS = src/kin/deriv.c
c3d_DEPS = importers/c3d.c importers/c3d_dump.c
c3d_malformed_DEPS = importers/c3d.c importers/c3d_dump.c
hyperdual_DEPS =
muscle_DEPS = src/dyn/muscle.c src/dyn/model.c src/dyn/lagrange.c
lagrange_DEPS = src/dyn/model.c src/dyn/lagrange.c src/dyn/muscle.c
newton_DEPS = src/dyn/model.c src/dyn/newton.c src/dyn/lagrange.c src/dyn/muscle.c
forward_DEPS = src/dyn/model.c src/dyn/forward.c src/dyn/lagrange.c src/dyn/muscle.c
