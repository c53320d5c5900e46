// The build keeps assert() on (GANTRY_ASSERTS, the default): a broken precondition in the library
// aborts the process instead of computing on garbage.
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>

#include <catch2/catch.hpp>

#include "brdf/median.h"

TEST_CASE("A broken precondition in the core aborts (assert() is on in this build)", "[build]") {
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    ::alarm(10);
    float none = 0;
    brdf::median_inplace(&none, 0);  // n must be > 0 (median.h)
    std::_Exit(0);
  }
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  CHECK(WIFSIGNALED(status));
  if (WIFSIGNALED(status)) CHECK(WTERMSIG(status) == SIGABRT);
}
