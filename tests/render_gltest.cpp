// Whole frames and the command-line tool: determinism, files, exit codes and error messages.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include <cubetrace/image_io.h>
#include <cubetrace/renderer.h>

#include "testsupport/gl_fixture.h"
#include "testsupport/temp_dir.h"

namespace cubetrace {
namespace {

class RenderGlTest : public test::GlTest {};

TEST_F(RenderGlTest, TwoRendersAreBitIdentical) {
    const Scene scene = loadScene("sphere-room");
    const RenderOptions options{.width = 64, .height = 48, .probeSize = 32};
    Image a, b;
    {
        Renderer r(scene, options);
        a = r.render();
    }
    {
        Renderer r(scene, options);
        b = r.render();
    }
    ASSERT_EQ(a.rgba.size(), std::size_t(64 * 48 * 4));
    EXPECT_TRUE(a.rgba == b.rgba);
}

TEST_F(RenderGlTest, StatsCountMirrorPixelsAndPasses) {
    const Scene scene = loadScene("torus");
    Renderer r(scene, {.width = 64, .height = 64, .probeSize = 32});
    FrameStats stats;
    const Image img = r.render(&stats);
    EXPECT_GT(stats.mirrorPixels, 64u * 64u / 20u);
    EXPECT_LT(stats.mirrorPixels, 64u * 64u);
    // The default method refines the probes' silhouettes and walks their hierarchy, both built
    // right after the bake.
    std::vector<std::string> passes;
    for (const auto& [name, ms] : stats.timeMs) passes.push_back(name);
    EXPECT_EQ(passes, (std::vector<std::string>{"gbuffer", "bake", "silhouettes", "hierarchy", "reflection", "compose"}));
    EXPECT_GE(stats.probes.size(), 1u);
    EXPECT_LE(stats.probes.size(), std::size_t(kDefaultProbeBudget));
    EXPECT_FALSE(stats.glRenderer.empty());
}

// ---- the cubetrace tool ------------------------------------------------------------------

struct CliRun {
    int code;
    std::string out, err;
};

CliRun cli(const std::string& args, const std::string& env = "") {
    test::TempDir tmp;
    const std::string cmd = env + " " + CUBETRACE_CLI_PATH + " " + args + " >" + (tmp / "out").string() + " 2>" +
                            (tmp / "err").string() + " </dev/null";
    const int status = std::system(cmd.c_str());
    auto slurp = [](const std::filesystem::path& p) {
        std::ifstream in(p);
        std::stringstream ss;
        ss << in.rdbuf();
        return ss.str();
    };
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(tmp / "out"), slurp(tmp / "err")};
}

TEST_F(RenderGlTest, CliRenderWritesPngAndStats) {
    test::TempDir dir;
    const CliRun r = cli("render --scene panel --size 48x32 --probe-size 16 --out " + (dir / "a.png").string());
    ASSERT_EQ(r.code, 0) << r.err;
    const Image img = readImage(dir / "a.png");
    EXPECT_EQ(img.width, 48);
    EXPECT_EQ(img.height, 32);
    std::ifstream in(dir / "a.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    for (const char* key : {"scene", "method", "width", "height", "probe_size", "mirror_pixels", "time_ms", "gl_renderer"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["scene"], "panel");
    EXPECT_EQ(j["width"], 48);
    EXPECT_TRUE(j["time_ms"].contains("reflection"));
    // The default method counts the bytes its rays read: probe texels and the BVH.
    ASSERT_TRUE(j["rays"]["bytes_per_ray"].is_number()) << j["rays"].dump();
    EXPECT_GT(j["rays"]["bytes_per_ray"].get<double>(), 0.0);
    EXPECT_NE(r.out.find("mirror"), std::string::npos) << r.out;
    // No temporary files left beside the results.
    int files = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++files;
    EXPECT_EQ(files, 2);
}

std::string slurpBinary(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST_F(RenderGlTest, CliBytesPerRayInStatsAndMetricsOnlyWhereCounted) {
    // rays.bytes_per_ray in the stats JSON and bytes_per_ray in metrics.json: a number for the
    // methods that count bytes (exact: the BVH), null for those that do not (envmap), never 0.
    test::TempDir dir;
    for (const char* method : {"exact", "envmap"}) {
        SCOPED_TRACE(method);
        const std::string m(method);
        const CliRun r = cli("render --scene panel --size 24x16 --probe-size 16 --method " + m + " --out " + (dir / (m + ".png")).string());
        ASSERT_EQ(r.code, 0) << r.err;
        std::ifstream in(dir / (m + ".json"));
        const nlohmann::json stats = nlohmann::json::parse(in);
        ASSERT_TRUE(stats["rays"].contains("bytes_per_ray"));
        const CliRun c = cli("compare --scene panel --size 24x16 --probe-size 16 --method " + m + " --out-dir " + (dir / m).string());
        ASSERT_EQ(c.code, 0) << c.err;
        std::ifstream min(dir / m / "metrics.json");
        const nlohmann::json metrics = nlohmann::json::parse(min);
        ASSERT_TRUE(metrics.contains("bytes_per_ray"));
        if (m == "exact") {
            ASSERT_TRUE(stats["rays"]["bytes_per_ray"].is_number());
            EXPECT_GT(stats["rays"]["bytes_per_ray"].get<double>(), 0.0);
            ASSERT_TRUE(metrics["bytes_per_ray"].is_number());
            // The same frame, rendered again: the count is deterministic.
            EXPECT_DOUBLE_EQ(metrics["bytes_per_ray"].get<double>(), stats["rays"]["bytes_per_ray"].get<double>());
            EXPECT_NE(c.out.find("bytes per ray"), std::string::npos) << c.out;
        } else {
            EXPECT_TRUE(stats["rays"]["bytes_per_ray"].is_null());
            EXPECT_TRUE(metrics["bytes_per_ray"].is_null());
            EXPECT_EQ(c.out.find("bytes per ray"), std::string::npos) << c.out;
        }
    }
}

TEST_F(RenderGlTest, CliRendersTwiceToIdenticalPngs) {
    test::TempDir dir;
    for (const char* name : {"a.png", "b.png"})
        ASSERT_EQ(cli("render --scene sphere-room --size 64x64 --probe-size 32 --out " + (dir / name).string()).code, 0);
    const std::string a = slurpBinary(dir / "a.png"), b = slurpBinary(dir / "b.png");
    EXPECT_FALSE(a.empty());
    EXPECT_TRUE(a == b) << "two renders of the same scene differ";
}

TEST_F(RenderGlTest, CliRendersAnObjFileWithAMirrorByName) {
    // A quad in front of the camera that --mirror turns into a mirror, above a floor.
    test::TempDir dir;
    std::ofstream(dir / "m.obj") << "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"
                                    "v -5 -2 -5\nv 5 -2 -5\nv 5 -2 5\nv -5 -2 5\n"
                                    "o panel\nf 1 2 3\nf 1 3 4\no floor\nf 5 8 7\nf 5 7 6\n";
    const CliRun r = cli("render --scene " + (dir / "m.obj").string() +
                         " --mirror panel --camera-pos 0,0,4 --camera-target 0,0,0 --size 32x32 --probe-size 16 --out " +
                         (dir / "m.png").string());
    ASSERT_EQ(r.code, 0) << r.err;
    std::ifstream in(dir / "m.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_GT(j["mirror_pixels"].get<int>(), 32 * 32 / 4);
}

TEST_F(RenderGlTest, CliExitCodesAndMessages) {
    test::TempDir dir;
    const std::string out = " --out " + (dir / "x.png").string();
    CliRun r = cli("render --scene nope" + out);
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("sphere-room"), std::string::npos) << r.err;  // lists the valid names
    r = cli("render --method nope" + out);
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("envmap"), std::string::npos) << r.err;
    EXPECT_EQ(cli("render --size 0x64" + out).code, 2);
    EXPECT_EQ(cli("render --size 9000x64" + out).code, 2);
    EXPECT_EQ(cli("render --camera-pos 1,2" + out).code, 2);
    EXPECT_EQ(cli("render --no-such-flag").code, 2);
    EXPECT_EQ(cli("").code, 2);
    r = cli("render --scene real:nope" + out);  // the bench's real models by name
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("engine, lightcycle, cornell"), std::string::npos) << r.err;
    r = cli("render --scene /nonexistent/model.glb" + out);
    EXPECT_EQ(r.code, 3);
    EXPECT_NE(r.err.find("/nonexistent/model.glb"), std::string::npos) << r.err;
    // A parent "folder" that is a regular file cannot be created, even by root.
    std::ofstream(dir / "plain-file") << "x";
    r = cli("render --size 8x8 --out " + (dir / "plain-file" / "x.png").string());
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_NE(r.err.find("plain-file"), std::string::npos) << r.err;
    EXPECT_EQ(cli("render --size 8x8 --mirror no-such-mesh" + out).code, 2);
    EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
}

TEST_F(RenderGlTest, CliListsScenesMethodsAndVersion) {
    CliRun r = cli("scenes");
    EXPECT_EQ(r.code, 0);
    for (const BuiltinSceneInfo& s : builtinScenes()) EXPECT_NE(r.out.find(std::string(s.name)), std::string::npos);
    r = cli("methods");
    EXPECT_EQ(r.code, 0);
    EXPECT_NE(r.out.find("envmap"), std::string::npos);
    r = cli("--version");
    EXPECT_EQ(r.code, 0);
    EXPECT_NE(r.out.find(CUBETRACE_VERSION), std::string::npos);
    EXPECT_EQ(cli("render --help").code, 0);
}

TEST_F(RenderGlTest, CliWithoutOpenGL45ExitsWith4) {
    // Mesa can be told to offer less than 4.5; the tool must say what it found and needs.
    test::TempDir dir;
    const CliRun r = cli("render --size 8x8 --out " + (dir / "x.png").string(), "MESA_GL_VERSION_OVERRIDE=3.3");
    EXPECT_EQ(r.code, 4) << r.err;
    EXPECT_NE(r.err.find("4.5"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace cubetrace
