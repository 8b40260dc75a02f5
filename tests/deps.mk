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
