// Unit tests of the shared optics (src/shared/optics.h).
#include <gtest/gtest.h>

#include "shared/optics.h"

using namespace caustics;

TEST(Optics, ReflectionKeepsTangentFlipsNormal) {
  vec3 d = normalize(vec3(1.0f, -1.0f, 0.0f));
  vec3 r = reflect_dir(d, vec3(0.0f, 1.0f, 0.0f));
  EXPECT_NEAR(r.x, d.x, 1e-6f);
  EXPECT_NEAR(r.y, -d.y, 1e-6f);
}
