// The headless context, KHR_debug routing, shader error reporting and GL object bookkeeping.
#include <gtest/gtest.h>

#include <fstream>

#include <cubetrace/error.h>
#include <cubetrace/headless_context.h>

#include "gl/debug.h"
#include "gl/objects.h"
#include "gl/shader.h"
#include "testsupport/gl_fixture.h"
#include "testsupport/temp_dir.h"

namespace cubetrace {
namespace {

class ContextGlTest : public test::GlTest {};

TEST_F(ContextGlTest, HasOpenGL45Core) {
    GLint major = 0, minor = 0, profile = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
    EXPECT_TRUE(major > 4 || (major == 4 && minor >= 5)) << glVersion();
    EXPECT_TRUE(profile & GL_CONTEXT_CORE_PROFILE_BIT);
    EXPECT_FALSE(test::glContext().platform().empty());
    EXPECT_NE(glRenderer(), "unknown");
}

TEST_F(ContextGlTest, DebugOutputReportsErrorsWithLabels) {
    test::CollectGlErrors collect;
    gl::Buffer buffer("my labelled buffer", 16);
    glNamedBufferSubData(buffer.id(), 8, 64, nullptr);  // past the end: GL_INVALID_VALUE
    EXPECT_FALSE(collect.errors().empty());
}

TEST_F(ContextGlTest, ObjectsAreCountedAndReleased) {
    const int before = gl::liveObjectCount();
    {
        gl::Buffer b("count buffer", 64);
        gl::Texture t("count texture", {.format = GL_RGBA8, .width = 4, .height = 4});
        gl::Texture c("count cube array", {.target = GL_TEXTURE_CUBE_MAP_ARRAY, .format = GL_R32F, .width = 8, .height = 8, .layers = 12});
        EXPECT_EQ(gl::liveObjectCount(), before + 3);
        gl::Texture moved = std::move(t);
        EXPECT_EQ(gl::liveObjectCount(), before + 3);
        EXPECT_EQ(t.id(), 0u);
    }
    EXPECT_EQ(gl::liveObjectCount(), before);
}

TEST_F(ContextGlTest, ATextureTheDriverCannotAllocateIsAnError) {
    // Past 2 GiB llvmpipe refuses the storage (GL_OUT_OF_MEMORY), and a texture without storage
    // reads as zero everywhere: the constructor says so instead, with the size. A GPU may well
    // allocate this much, so only where the limit is known.
    if (!isSoftwareRenderer()) GTEST_SKIP() << "the 2 GiB limit is the software renderer's";
    test::CollectGlErrors collect;  // the driver's own error report is expected here
    const int before = gl::liveObjectCount();
    try {
        gl::Texture t("too large", {.target = GL_TEXTURE_2D_ARRAY, .format = GL_RG32UI, .width = 2048, .height = 2048, .layers = 65});
        ADD_FAILURE() << "2048 x 2048 x 65 RG32UI (2.03 GiB) was allocated";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Usage);
        EXPECT_NE(std::string(e.what()).find("'too large'"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("65 layers"), std::string::npos) << e.what();
    }
    EXPECT_EQ(gl::liveObjectCount(), before);  // the failed texture's name was released
    // The driver's error flag stays set for whoever reads it next (the tests that expect none).
    while (glGetError() != GL_NO_ERROR) {
    }
}

TEST_F(ContextGlTest, CompileErrorNamesFileAndLine) {
    test::TempDir dir;
    std::filesystem::create_directories(dir / "common");
    std::ofstream(dir / "common/broken.glsl") << "// line 1\nfloat broken() { return undefinedThing; }\n";
    std::ofstream(dir / "broken.frag.glsl") << "#version 450 core\n#include \"common/broken.glsl\"\nout vec4 c;\nvoid main() { c = vec4(broken()); }\n";
    const gl::ShaderSources sources(dir.path());
    test::CollectGlErrors expected;  // Mesa also reports the compile error through KHR_debug
    try {
        gl::buildProgram(sources, {.label = "broken", .stages = {"fullscreen.vert.glsl", "broken.frag.glsl"}});
        FAIL() << "expected a compile error";
    } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("common/broken.glsl:2"), std::string::npos) << what;
        EXPECT_NE(what.find("broken.frag.glsl"), std::string::npos) << what;
    }
}

TEST_F(ContextGlTest, EveryEmbeddedProgramCompiles) {
    const gl::ShaderSources sources;
    for (const std::vector<std::string>& stages : std::vector<std::vector<std::string>>{
             {"gbuffer.vert.glsl", "gbuffer.frag.glsl"},
             {"probe_bake.vert.glsl", "probe_bake.frag.glsl"},
             {"fullscreen.vert.glsl", "envmap.frag.glsl"},
             {"fullscreen.vert.glsl", "compose.frag.glsl"}}) {
        EXPECT_NO_THROW(gl::buildProgram(sources, {.label = stages.back(), .stages = stages})) << stages.back();
    }
}

}  // namespace
}  // namespace cubetrace
