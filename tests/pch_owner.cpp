// The target that builds the tests' precompiled header (tests/CMakeLists.txt):
// a program of no test (gtest_main with no TEST), so that building one test
// builds no other.
