# NAME_DEPS: sources linked into tests/test_NAME besides the test itself (one line per test).
filter_DEPS = src/kin/filter.c
gapfill_DEPS =
