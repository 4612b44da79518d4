// The surfaceCheck verdict as a test expectation (header-only: tests/support's library is linked by
// the benches too, which have no GoogleTest). Skips the test when OpenFOAM is not installed, so
// call it last.
#pragma once

#include "tests/support/foam.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace meshprep::test {

inline void expect_surface_check_accepts(const std::filesystem::path& mesh) {
  if (!have_surface_check()) GTEST_SKIP() << "OpenFOAM surfaceCheck not installed";
  const FoamVerdict sc = foam_surface_check(mesh);
  EXPECT_TRUE(sc.closed) << sc.log;
  EXPECT_TRUE(sc.no_illegal) << sc.log;
}

}  // namespace meshprep::test
