// Test support for the GL tests (tests/gl_*_test.cpp): one headless context per test process,
// with synchronous debug output. Where none can be made the tests skip, saying why, unless
// CAUSTICS_REQUIRE_GL or CI is set (CI runs them on Mesa's llvmpipe, so there a missing context
// is a failure, not a skip).
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <string>

#include "gl/context.h"

namespace caustics::gl::testing {

struct SharedContext {
  std::unique_ptr<HeadlessContext> context;
  std::string reason;  // why there is none
};

inline SharedContext& shared_context() {
  static SharedContext shared = [] {
    SharedContext s;
    HeadlessContext::Options options;
    options.debug = true;
    s.context = HeadlessContext::try_create(options, &s.reason);
    return s;
  }();
  return shared;
}

// The fixture of every GL test: makes the shared context current, or skips.
class GlTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SharedContext& shared = shared_context();
    if (!shared.context) {
      if (std::getenv("CAUSTICS_REQUIRE_GL") != nullptr || std::getenv("CI") != nullptr)
        FAIL() << shared.reason;
      GTEST_SKIP() << shared.reason;
    }
    shared.context->make_current();
    throw_gl_errors("before the test");
  }
  void TearDown() override {
    if (shared_context().context) throw_gl_errors("after the test");
  }
  const DeviceInfo& device() const { return shared_context().context->info(); }
};

}  // namespace caustics::gl::testing
