//! End-to-end test package of cafesim: the tests in `tests/` run the built binaries as a user would.
