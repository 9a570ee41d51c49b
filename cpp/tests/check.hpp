// A few checks for flexjoint's C++ unit tests (no test framework): each test executable
// runs its checks, prints every failure with its file and line, and exits non-zero if any
// failed; CTest (CMakeLists.txt) runs the executables.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

namespace fj_test {

inline int& failures() {
  static int count = 0;
  return count;
}

inline int& checks() {
  static int count = 0;
  return count;
}

inline void report(bool ok, const char* what, const char* file, int line,
                   const std::string& detail = "") {
  ++checks();
  if (ok) return;
  ++failures();
  std::fprintf(stderr, "%s:%d: FAILED %s %s\n", file, line, what, detail.c_str());
}

// The exit code of main: 0 if every check held; prints the count either way.
inline int finish(const char* name) {
  std::printf("%s: %d checks, %d failed\n", name, checks(), failures());
  return failures() == 0 ? 0 : 1;
}

// A value with all its digits, for the failure messages.
inline std::string digits(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

}  // namespace fj_test

#define CHECK(cond) ::fj_test::report(static_cast<bool>(cond), #cond, __FILE__, __LINE__)
// |a - b| <= tol, with both values printed on failure
#define CHECK_NEAR(a, b, tol)                                                               \
  do {                                                                                     \
    const double fj_a_ = (a), fj_b_ = (b);                                                 \
    ::fj_test::report(std::abs(fj_a_ - fj_b_) <= (tol), #a " ~ " #b, __FILE__, __LINE__,   \
                      "(" + ::fj_test::digits(fj_a_) + " vs " + ::fj_test::digits(fj_b_) + ")"); \
  } while (0)
// the same bits (NaN never passes)
#define CHECK_BITS(a, b) CHECK_NEAR(a, b, 0.0)
// the statement throws exception type E
#define CHECK_THROWS(stmt, E)                                    \
  do {                                                           \
    bool fj_thrown_ = false;                                     \
    try {                                                        \
      stmt;                                                      \
    } catch (const E&) {                                         \
      fj_thrown_ = true;                                         \
    }                                                            \
    ::fj_test::report(fj_thrown_, #stmt " throws " #E, __FILE__, __LINE__); \
  } while (0)
