// Shared headless GL context for *_gltest.cpp: created once per test process, with a
// KHR_debug handler that turns every GL error into a test failure.
#pragma once

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <cubetrace/headless_context.h>

namespace cubetrace::test {

/// The process-wide context (debug on). Skips nothing: a machine without GL fails the test.
HeadlessContext& glContext();

/// While alive, GL error messages are collected instead of failing the test (for tests that
/// provoke errors on purpose, like a broken shader).
class CollectGlErrors {
public:
    CollectGlErrors();
    ~CollectGlErrors();
    CollectGlErrors(const CollectGlErrors&) = delete;
    CollectGlErrors& operator=(const CollectGlErrors&) = delete;
    const std::vector<std::string>& errors() const { return errors_; }

private:
    std::vector<std::string> errors_;
};

class GlTest : public ::testing::Test {
protected:
    void SetUp() override;
};

}  // namespace cubetrace::test
