#pragma once
/// Always-on invariant check (STYLE.md error channel 1): a broken internal invariant aborts
/// with file:line and the condition, in every build type.

#include <cstdio>
#include <cstdlib>

namespace chessarm::detail {
[[noreturn]] inline void assert_fail(const char* cond, const char* file, int line,
                                     const char* msg) {
  std::fprintf(stderr, "%s:%d: invariant violated: %s%s%s\n", file, line, cond,
               msg[0] != '\0' ? " -- " : "", msg);
  std::abort();
}
}  // namespace chessarm::detail

#define CHESSARM_ASSERT(cond)                                              \
  ((cond) ? static_cast<void>(0)                                           \
          : ::chessarm::detail::assert_fail(#cond, __FILE__, __LINE__, ""))
#define CHESSARM_ASSERT_MSG(cond, msg)                                     \
  ((cond) ? static_cast<void>(0)                                           \
          : ::chessarm::detail::assert_fail(#cond, __FILE__, __LINE__, msg))
