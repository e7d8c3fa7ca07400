// The shader preprocessor: #include with #line, defines after #version, error locations.
#include <gtest/gtest.h>

#include <fstream>

#include <cubetrace/error.h>

#include "gl/shader.h"
#include "testsupport/temp_dir.h"

namespace cubetrace {
namespace {

void write(const std::filesystem::path& p, const std::string& text) {
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p) << text;
}

TEST(ShaderPreprocess, IncludesOnceWithLineMarkersAndDefines) {
    test::TempDir dir;
    write(dir / "common/a.glsl", "float a() { return 1.0; }\n");
    write(dir / "common/b.glsl", "#include \"common/a.glsl\"\nfloat b() { return a(); }\n");
    write(dir / "main.frag.glsl", "#version 450 core\n#include \"common/a.glsl\"\n#include \"common/b.glsl\"\nvoid main() {}\n");
    const gl::ShaderSources sources(dir.path());
    const gl::PreprocessedShader pre = gl::preprocessShader(sources, "main.frag.glsl", {{"STEPS", "256"}});

    EXPECT_EQ(pre.files, (std::vector<std::string>{"main.frag.glsl", "common/a.glsl", "common/b.glsl"}));
    const std::string expected =
        "#version 450 core\n"
        "#define STEPS 256\n"
        "#line 2 0\n"
        "#line 1 1\n"
        "float a() { return 1.0; }\n"
        "#line 3 0\n"
        "#line 1 2\n"
        "#line 2 2\n"  // a.glsl again: included once only
        "float b() { return a(); }\n"
        "#line 4 0\n"
        "void main() {}\n";
    EXPECT_EQ(pre.text, expected);
}

TEST(ShaderPreprocess, MissingIncludeNamesFileAndLine) {
    test::TempDir dir;
    write(dir / "x.comp.glsl", "#version 450 core\n\n#include \"nope.glsl\"\n");
    const gl::ShaderSources sources(dir.path());
    try {
        gl::preprocessShader(sources, "x.comp.glsl", {});
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("x.comp.glsl:3"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("nope.glsl"), std::string::npos) << e.what();
    }
}

TEST(ShaderPreprocess, IncludeCycleIsAnError) {
    test::TempDir dir;
    write(dir / "a.glsl", "#include \"b.glsl\"\n");
    write(dir / "b.glsl", "#include \"a.glsl\"\n");
    write(dir / "m.vert.glsl", "#version 450 core\n#include \"a.glsl\"\n");
    const gl::ShaderSources sources(dir.path());
    EXPECT_THROW(gl::preprocessShader(sources, "m.vert.glsl", {}), Error);
}

TEST(ShaderPreprocess, RequiresVersionFirst) {
    test::TempDir dir;
    write(dir / "m.vert.glsl", "void main() {}\n");
    const gl::ShaderSources sources(dir.path());
    EXPECT_THROW(gl::preprocessShader(sources, "m.vert.glsl", {}), Error);
}

TEST(ShaderPreprocess, DiskOverridesEmbeddedAndEmbeddedIsComplete) {
    const gl::ShaderSources embedded;
    ASSERT_TRUE(embedded.find("common/shading.glsl").has_value());
    test::TempDir dir;
    write(dir / "common/shading.glsl", "// overridden\n");
    const gl::ShaderSources disk(dir.path());
    EXPECT_EQ(*disk.find("common/shading.glsl"), "// overridden\n");
    EXPECT_TRUE(disk.find("compose.frag.glsl").has_value());  // falls back to the embedded copy
    EXPECT_FALSE(disk.find("no/such.glsl").has_value());
}

TEST(ShaderPreprocess, MapsMesaAndNvidiaLogLocations) {
    const std::vector<std::string> files = {"main.frag.glsl", "common/cube.glsl"};
    EXPECT_EQ(gl::mapShaderLog("1:12(7): error: x undeclared", files), "common/cube.glsl:12:7: error: x undeclared");
    EXPECT_EQ(gl::mapShaderLog("0(3) : error C1008: bad", files), "main.frag.glsl:3 : error C1008: bad");
    EXPECT_EQ(gl::mapShaderLog("a\n0:4(1): warning: w", files), "a\nmain.frag.glsl:4:1: warning: w");
}

}  // namespace
}  // namespace cubetrace
