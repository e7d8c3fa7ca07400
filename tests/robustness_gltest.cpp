// Hostile views, options and environments, with GL: scenes without mirrors, mirrors seen edge-on
// or filling the screen, a camera inside a mirror, a probe inside an opaque object, a camera
// looking straight down, a broken shader from --shader-dir, OpenGL below 4.5, unwritable or
// interrupted output. Every reflection method must render them without a GL error (the fixture
// fails on any), with finite results, and the tool must answer with its documented exit codes.
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cubetrace/error.h>
#include <cubetrace/image_io.h>
#include <cubetrace/renderer.h>
#include <cubetrace/scene.h>

#include "gl/shader_sources.h"
#include "scene/builtin_scenes.h"
#include "testsupport/cli_run.h"
#include "testsupport/gl_fixture.h"
#include "testsupport/temp_dir.h"

namespace cubetrace {
namespace {

namespace fs = std::filesystem;
using test::runCli;
using test::TempDir;

#define EXPECT_CONTAINS(haystack, needle) \
    EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "in: " << (haystack)

class RobustnessGlTest : public test::GlTest {};

// Small frames keep a run of every method over every case to a few seconds on llvmpipe.
constexpr int kSize = 32;

struct Frame {
    Image image;
    FrameStats stats;
    FrameCapture capture;
};

Frame renderFrame(const Scene& scene, RenderOptions options) {
    Renderer renderer(scene, options);
    Frame f;
    f.image = renderer.render(&f.stats, &f.capture);
    return f;
}

bool finite(const glm::vec4& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) && std::isfinite(v.w); }

/// What every frame must satisfy, whatever it shows: the full image, finite reflected radiance
/// and hit points, and a known status in every pixel.
void expectSane(const Frame& f, const std::string& what) {
    SCOPED_TRACE(what);
    EXPECT_EQ(f.image.rgba.size(), std::size_t(f.image.width) * std::size_t(f.image.height) * 4);
    int bad = 0;
    for (std::size_t i = 0; i < f.capture.reflection.size(); ++i) {
        const float status = f.capture.hit[i].w;
        const bool ok = finite(f.capture.reflection[i]) && finite(f.capture.hit[i]) &&
                        (status == 0.0f || status == 1.0f || status == 2.0f || status == 3.0f);
        if (!ok && bad++ < 3)
            ADD_FAILURE() << "pixel " << i << ": reflection (" << f.capture.reflection[i].x << ", "
                          << f.capture.reflection[i].y << ", " << f.capture.reflection[i].z << "), status " << status;
    }
}

std::vector<std::string> methodNames() {
    std::vector<std::string> out;
    for (const MethodInfo& m : reflectionMethods()) out.emplace_back(m.name);
    return out;
}

/// Renders `scene` with every method; returns the mirror pixel counts (equal for all methods:
/// the G-buffer decides them).
std::size_t renderWithEveryMethod(const Scene& scene, const std::string& what, RenderOptions options = {}) {
    options.width = options.height = kSize;
    options.probeSize = 16;
    std::size_t mirrorPixels = 0;
    for (const std::string& method : methodNames()) {
        options.method = method;
        try {
            const Frame f = renderFrame(scene, options);
            expectSane(f, what + ", " + method);
            mirrorPixels = f.stats.mirrorPixels;
        } catch (const Error& e) {
            // A method may refuse a scene it is not made for (planar wants one flat mirror), but
            // only with a message a user can act on; an internal error is a bug.
            EXPECT_NE(e.kind(), ErrorKind::Internal) << what << ", " << method << ": " << e.what();
            std::printf("  %s: %s refuses: %s\n", what.c_str(), method.c_str(), e.what());
        }
    }
    return mirrorPixels;
}

Scene withCamera(Scene scene, glm::vec3 position, glm::vec3 target) {
    scene.camera.position = position;
    scene.camera.target = target;
    return scene;
}

const Mesh& meshNamed(const Scene& scene, std::string_view name) {
    for (const Mesh& mesh : scene.meshes)
        if (mesh.name == name) return mesh;
    throw std::runtime_error("no mesh " + std::string(name));
}

// ---- hostile views ----------------------------------------------------------------------------

TEST_F(RobustnessGlTest, SceneWithoutMirrorsRendersWithEveryMethod) {
    Scene scene = loadScene("sphere-room");
    for (Material& m : scene.materials) m.mirror = false;
    EXPECT_EQ(renderWithEveryMethod(scene, "no mirrors"), 0u);
}

TEST_F(RobustnessGlTest, MirrorSeenEdgeOnRendersWithEveryMethod) {
    // The planar mirror lies in z = 0: a camera in that plane sees it as a line, and one 1 mm
    // in front of it at a grazing angle, where reflected rays run along the glass.
    const Scene planar = loadScene("planar");
    const glm::vec3 c = builtin::kPlanarMirrorCenter;
    const std::size_t edgeOn = renderWithEveryMethod(withCamera(planar, c + glm::vec3(3.0f, 0.0f, 0.0f), c), "edge-on");
    EXPECT_LE(edgeOn, std::size_t(kSize)) << "more than one column of an edge-on mirror";
    renderWithEveryMethod(withCamera(planar, c + glm::vec3(3.0f, 0.0f, 0.001f), c), "grazing");
}

TEST_F(RobustnessGlTest, MirrorCoveringTheScreenRendersWithEveryMethod) {
    // 25 cm in front of the 2 x 1.5 m mirror, a 45-degree field of view sees 21 cm of it.
    const Scene planar = loadScene("planar");
    const glm::vec3 c = builtin::kPlanarMirrorCenter;
    EXPECT_EQ(renderWithEveryMethod(withCamera(planar, c + glm::vec3(0.0f, 0.0f, 0.25f), c), "full screen"),
              std::size_t(kSize * kSize));
}

TEST_F(RobustnessGlTest, CameraInsideAMirrorRendersWithEveryMethod) {
    // Inside the sphere of sphere-room, off its centre: every pixel is the mirror's inner side,
    // and rays bounce inside it until the bounce budget ends.
    const Scene scene = withCamera(loadScene("sphere-room"), glm::vec3(0.2f, 0.1f, 0.0f), glm::vec3(0.0f, 0.0f, -1.0f));
    EXPECT_EQ(renderWithEveryMethod(scene, "inside the mirror"), std::size_t(kSize * kSize));
}

TEST_F(RobustnessGlTest, ProbeInsideAnOpaqueObjectRendersWithEveryMethod) {
    // A probe at the centre of a box sees only the box's inside: nothing it stores is what a
    // reflected ray meets, and the methods must still finish (cubemap tracing: unknown rays).
    const Scene scene = loadScene("sphere-room");
    const glm::vec3 inBox = scene.worldBounds(meshNamed(scene, "box-red")).center();
    EXPECT_GT(renderWithEveryMethod(scene, "probe in a box", {.probes = {inBox}}), 0u);
}

TEST_F(RobustnessGlTest, CameraLookingStraightDownSeesTheScene) {
    // Up (+Y) parallel to the view direction made glm::lookAt return NaN: an empty grey image
    // with 0 mirror pixels. The sphere right below must fill the middle of the frame.
    const Scene scene = withCamera(loadScene("sphere-room"), glm::vec3(0.0f, 4.0f, 0.0f), glm::vec3(0.0f));
    EXPECT_GT(renderWithEveryMethod(scene, "top view"), std::size_t(kSize * kSize / 8));
}

// ---- the tool -----------------------------------------------------------------------------------

TEST_F(RobustnessGlTest, CliWithoutOpenGL45ExitsWith4ForEveryTool) {
    // Mesa offers what this variable says; every tool that renders must name what it found and needs.
    TempDir dir;
    for (const std::string& args :
         {"render --size 8x8 --out " + (dir / "x.png").string(), "compare --size 8x8 --out-dir " + (dir / "c").string(),
          "bench --quick --out " + (dir / "b").string()}) {
        const test::CliRun r = runCli(args, "MESA_GL_VERSION_OVERRIDE=3.3");
        EXPECT_EQ(r.code, 4) << args << ": " << r.err;
        EXPECT_CONTAINS(r.err, "4.5");
        EXPECT_CONTAINS(r.err, "3.3");
    }
    EXPECT_FALSE(fs::exists(dir / "x.png"));
    // Listing needs no GL.
    EXPECT_EQ(runCli("scenes", "MESA_GL_VERSION_OVERRIDE=3.3").code, 0);
    EXPECT_EQ(runCli("methods", "MESA_GL_VERSION_OVERRIDE=3.3").code, 0);
}

TEST_F(RobustnessGlTest, BrokenShaderFromShaderDirNamesFileAndLine) {
    // A copy of the embedded compose.frag.glsl with one bad line: the #line bookkeeping of the
    // preprocessor must bring the compiler's complaint back to that file and line.
    std::string text;
    for (const gl::EmbeddedShader& s : gl::embeddedShaders())
        if (s.path == "compose.frag.glsl") text = std::string(s.text);
    ASSERT_FALSE(text.empty()) << "no embedded compose.frag.glsl";
    std::istringstream in(text);
    std::string broken, line;
    int lineNo = 0;
    constexpr int kBadLine = 6;
    while (std::getline(in, line)) {
        if (++lineNo == kBadLine) broken += "this is not GLSL;\n";
        broken += line + "\n";
    }
    ASSERT_GT(lineNo, kBadLine);
    TempDir dir;
    std::ofstream(dir / "compose.frag.glsl") << broken;
    const test::CliRun r = runCli("render --scene planar --size 8x8 --probe-size 4 --shader-dir " + dir.path().string() +
                                  " --out " + (dir / "x.png").string());
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_CONTAINS(r.err, "compose.frag.glsl:" + std::to_string(kBadLine));
    EXPECT_FALSE(fs::exists(dir / "x.png"));
}

TEST_F(RobustnessGlTest, CliAnswersHostileFlagsWithUsageErrors) {
    TempDir dir;
    const std::string out = " --size 8x8 --probe-size 4 --out " + (dir / "x.png").string();
    for (const char* args : {"render --fov 0", "render --fov 180", "render --fov nan", "render --probe-size 0",
                             "render --probe-size 99999", "render --bounces 0", "render --camera-pos nan,0,0",
                             "render --camera-pos 0,0,0 --camera-target 0,0,0", "render --probes '1,2,3;'",
                             "render --method ''", "render --scene ''", "render --scene /dev/zero.obj", "render --camera-up 0,0,0",
                             "render --shader-dir /nonexistent-shader-folder"}) {
        const test::CliRun r = runCli(std::string(args) + out);
        EXPECT_TRUE(r.code == 2 || r.code == 3) << args << ": exit " << r.code << ": " << r.err;
        EXPECT_FALSE(r.err.empty()) << args;
    }
    EXPECT_FALSE(fs::exists(dir / "x.png"));
}

TEST_F(RobustnessGlTest, SceneFileWithoutMirrorsRendersAndCompares) {
    TempDir dir;
    std::ofstream(dir / "plain.obj") << "v -5 0 -5\nv 5 0 -5\nv 5 0 5\nv -5 0 5\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                        "o floor\nf 1 4 3\nf 1 3 2\no tri\nf 5 6 7\n";
    test::CliRun r = runCli("render --scene " + (dir / "plain.obj").string() + " --size 16x16 --out " +
                            (dir / "plain.png").string());
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_CONTAINS(r.out, "0 pixels (0.0 %");
    std::ifstream stats(dir / "plain.json");
    EXPECT_EQ(nlohmann::json::parse(stats)["mirror_pixels"], 0);

    r = runCli("compare --scene " + (dir / "plain.obj").string() + " --size 16x16 --out-dir " + (dir / "c").string());
    ASSERT_EQ(r.code, 0) << r.err;
    // Its figures count no ray; a hit accuracy of 0 must not read as a failure of the method.
    EXPECT_CONTAINS(r.err, "no mirror pixel in view");
    std::ifstream metrics(dir / "c" / "metrics.json");
    const nlohmann::json j = nlohmann::json::parse(metrics);
    EXPECT_EQ(j["mirror_pixels"], 0);
    // JSON has no NaN: a division by zero would show as null (nlohmann's rendering of NaN).
    for (const char* key : {"hit_accuracy", "hit_accuracy_strict", "false_hits", "unresolved", "mae", "ssim"})
        EXPECT_TRUE(j[key].is_number()) << key << " = " << j[key];
}

TEST_F(RobustnessGlTest, FlattenedMirrorCompares) {
    // A mirror triangle under a node scale of (1, 1, 0): its world normals were NaN, and the
    // Embree reference of `cubetrace compare` aborted on the NaN rays.
    TempDir dir;
    const float positions[9] = {-1, -1, 0, 1, -1, 0, 0, 1, 0};
    std::string bin(sizeof positions, '\0');
    std::memcpy(bin.data(), positions, sizeof positions);
    static const char* const kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string b64;  // 36 bytes: a multiple of 3, no padding
    for (std::size_t i = 0; i < bin.size(); i += 3) {
        const std::uint32_t t = std::uint32_t(std::uint8_t(bin[i])) << 16 | std::uint32_t(std::uint8_t(bin[i + 1])) << 8 |
                                std::uint8_t(bin[i + 2]);
        for (int k = 3; k >= 0; --k) b64 += kAlphabet[(t >> (6 * k)) & 63];
    }
    const nlohmann::json doc = {
        {"asset", {{"version", "2.0"}}},
        {"nodes", {{{"mesh", 0}, {"scale", {1, 1, 0}}}}},
        {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"material", 0}}}}}}},
        {"materials", {{{"pbrMetallicRoughness", {{"metallicFactor", 1}, {"roughnessFactor", 0}}}}}},
        {"buffers", {{{"byteLength", 36}, {"uri", "data:application/octet-stream;base64," + b64}}}},
        {"bufferViews", {{{"buffer", 0}, {"byteLength", 36}}}},
        {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}}}},
    };
    std::ofstream(dir / "flat.gltf") << doc.dump();
    const test::CliRun r = runCli("compare --scene " + (dir / "flat.gltf").string() +
                                  " --method exact --size 16x16 --out-dir " + (dir / "c").string());
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_CONTAINS(r.err, "flattens");
}

TEST_F(RobustnessGlTest, UnwritableOutputFailsWith3BeforeRendering) {
    TempDir dir;
    std::ofstream(dir / "plain-file") << "x";
    const fs::path blocked = dir / "plain-file" / "sub";
    // A writable image but an unwritable stats file: nothing may be written at all.
    test::CliRun r = runCli("render --size 8x8 --probe-size 4 --out " + (dir / "a.png").string() + " --stats " +
                            (blocked / "a.json").string());
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_CONTAINS(r.err, "plain-file");
    EXPECT_FALSE(fs::exists(dir / "a.png"));
    r = runCli("compare --size 8x8 --probe-size 4 --out-dir " + blocked.string());
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_CONTAINS(r.err, "plain-file");
    EXPECT_EQ(r.err.find("reference"), std::string::npos) << "compare traced before checking its output";
}

TEST_F(RobustnessGlTest, InterruptedRenderNeverLeavesATruncatedFile) {
    // Kill the tool at growing delays, up to one after it has finished by itself: at every point
    // the final names hold either nothing or a whole file (temporary file + rename).
    TempDir dir;
    const fs::path png = dir / "frame.png", json = dir / "frame.json";
    // Built before fork: between fork and exec the child may only make async-signal-safe calls.
    const std::string cli = CUBETRACE_CLI_PATH, out = png.string();
    bool finished = false;
    for (int delayMs = 100; !finished && delayMs < 20000; delayMs *= 2) {
        fs::remove(png);
        fs::remove(json);
        const pid_t pid = ::fork();
        ASSERT_GE(pid, 0);
        if (pid == 0) {
            const int devNull = ::open("/dev/null", O_WRONLY);  // keep the test log clean
            ::dup2(devNull, STDOUT_FILENO);
            ::dup2(devNull, STDERR_FILENO);
            ::execl(cli.c_str(), cli.c_str(), "render", "--scene", "sphere-room", "--method", "envmap", "--size",
                    "256x256", "--probe-size", "128", "--out", out.c_str(), static_cast<char*>(nullptr));
            ::_exit(127);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(delayMs));
        ::kill(pid, SIGKILL);
        int status = 0;
        ::waitpid(pid, &status, 0);
        finished = WIFEXITED(status);
        if (finished) {
            EXPECT_EQ(WEXITSTATUS(status), 0);
        }
        if (fs::exists(png)) {
            const Image image = readImage(png);  // throws on a truncated PNG
            EXPECT_EQ(image.width, 256);
        }
        if (fs::exists(json)) {
            std::ifstream in(json);
            EXPECT_TRUE(nlohmann::json::accept(in)) << "truncated " << json;
        }
    }
    EXPECT_TRUE(finished) << "the render never finished within the longest delay";
}

}  // namespace
}  // namespace cubetrace
