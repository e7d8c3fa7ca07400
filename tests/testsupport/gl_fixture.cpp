#include "testsupport/gl_fixture.h"

#include <memory>

#include "gl/debug.h"

namespace cubetrace::test {

namespace {
void failOnErrors() {
    gl::enableDebugOutput([](const gl::DebugMessage& m) {
        if (m.isError) ADD_FAILURE() << "GL error: " << m.text;
    });
}
}  // namespace

HeadlessContext& glContext() {
    static std::unique_ptr<HeadlessContext> context = [] {
        auto c = std::make_unique<HeadlessContext>(HeadlessContextOptions{.debug = true});
        failOnErrors();
        return c;
    }();
    return *context;
}

CollectGlErrors::CollectGlErrors() {
    glContext();
    gl::enableDebugOutput([this](const gl::DebugMessage& m) {
        if (m.isError) errors_.push_back(m.text);
    });
}

CollectGlErrors::~CollectGlErrors() { failOnErrors(); }

void GlTest::SetUp() { glContext(); }

}  // namespace cubetrace::test
