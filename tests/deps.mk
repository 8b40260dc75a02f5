# NAME_DEPS: sources linked into tests/test_NAME besides the test itself (one line per test).
