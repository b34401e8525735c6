// Test helper: two gas states bitwise equal, particle by particle (thread-count tests).
#pragma once

#include <gtest/gtest.h>

#include "domain/particles.hpp"

namespace kestrel::test_support {

inline void expect_same_gas(const GasParticles& one, const GasParticles& two) {
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    ASSERT_EQ(one.id[i], two.id[i]);
    ASSERT_EQ(one.x[i], two.x[i]) << i;
    ASSERT_EQ(one.y[i], two.y[i]) << i;
    ASSERT_EQ(one.z[i], two.z[i]) << i;
    ASSERT_EQ(one.vx[i], two.vx[i]) << i;
    ASSERT_EQ(one.vy[i], two.vy[i]) << i;
    ASSERT_EQ(one.vz[i], two.vz[i]) << i;
    ASSERT_EQ(one.u[i], two.u[i]) << i;
    ASSERT_EQ(one.h[i], two.h[i]) << i;
  }
}

}  // namespace kestrel::test_support
