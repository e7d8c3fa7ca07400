// cubetrace-view in scripted mode, in a real X server (ctest runs this under xvfb-run): what
// the viewer shows after a script must be what `cubetrace render` makes of the same view. The
// viewer's stats JSON says the view (camera, method, options, probes); the tool renders it
// headless (EGL) and the two PNGs must agree to 1/255 per channel. Both run the same passes on
// the same driver, so in practice they are identical; the tolerance is for drivers that round
// differently between a window's context and a headless one.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cubetrace/image_io.h>

#include "testsupport/temp_dir.h"

namespace cubetrace {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

constexpr int kTolerance = 1;  // per channel, of 255

struct ToolRun {
    int code = -1;
    std::string out, err;
};

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

ToolRun run(const std::string& program, const std::string& args, const test::TempDir& tmp) {
    const std::string cmd = program + " " + args + " >" + (tmp / "stdout").string() + " 2>" + (tmp / "stderr").string() +
                            " </dev/null";
    const int status = std::system(cmd.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(tmp / "stdout"), slurp(tmp / "stderr")};
}

ToolRun view(const std::string& args, const test::TempDir& tmp) { return run(CUBETRACE_VIEW_PATH, args, tmp); }

Json readJson(const fs::path& p) {
    std::ifstream in(p);
    return Json::parse(in);
}

std::string vec3(const Json& v) {
    std::ostringstream s;
    s.precision(9);  // floats round-trip in 9 significant digits
    s << v[0].get<float>() << "," << v[1].get<float>() << "," << v[2].get<float>();
    return s.str();
}

/// The `cubetrace render` arguments that reproduce the view a viewer screenshot's JSON describes.
std::string renderArgsFor(const Json& j) {
    std::string probes;
    for (const Json& p : j["probes"]) {
        if (!probes.empty()) probes += ';';
        probes += vec3(p);
    }
    const Json& v = j["viewer"];
    std::ostringstream s;
    s << "--scene " << v["scene_source"].get<std::string>() << " --camera-pos " << vec3(j["camera"]["position"])
      << " --camera-target " << vec3(j["camera"]["target"]) << " --fov " << j["camera"]["fov_y_degrees"].get<float>()
      << " --size " << j["width"].get<int>() << "x" << j["height"].get<int>() << " --method " << j["method"].get<std::string>()
      << " --bounces " << v["bounces"].get<int>() << " --self " << v["self"].get<std::string>() << " --unresolved "
      << v["unresolved"].get<std::string>() << " --path " << v["path"].get<std::string>();
    if (j["probe_size"].get<int>() > 0) s << " --probe-size " << j["probe_size"].get<int>();
    s << " --steps " << v["steps"].get<int>();
    if (!probes.empty()) s << " --probes '" << probes << "'";
    return s.str();
}

/// Pixels of `a` and `b` that differ by more than kTolerance in any channel; fails on a size
/// mismatch.
std::size_t pixelsApart(const Image& a, const Image& b, int* largest) {
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    if (a.rgba.size() != b.rgba.size()) return a.rgba.size() + b.rgba.size();
    std::size_t apart = 0;
    *largest = 0;
    for (std::size_t i = 0; i < a.rgba.size(); i += 4) {
        int d = 0;
        for (std::size_t c = 0; c < 3; ++c) d = std::max(d, std::abs(int(a.rgba[i + c]) - int(b.rgba[i + c])));
        *largest = std::max(*largest, d);
        apart += d > kTolerance;
    }
    return apart;
}

/// Renders the screenshot's view with the command-line tool (plus `extra` flags) and checks that
/// `compareWith` (default: the PNG it writes) matches the screenshot.
void expectSameAsRender(const fs::path& screenshot, const test::TempDir& tmp, const std::string& extra = "",
                        const std::string& compareSuffix = "") {
    SCOPED_TRACE(screenshot.string());
    ASSERT_TRUE(fs::exists(screenshot));
    const Json j = readJson(fs::path(screenshot).replace_extension(".json"));
    const fs::path out = tmp / fs::path("render-").concat(screenshot.stem().string()).concat(".png");
    const std::string args = "render " + renderArgsFor(j) + " --out " + out.string() + " " + extra;
    const ToolRun r = run(CUBETRACE_CLI_PATH, args, tmp);
    ASSERT_EQ(r.code, 0) << args << "\n" << r.err;
    const fs::path rendered = compareSuffix.empty() ? out : tmp / out.stem().concat(compareSuffix).concat(".png");
    int largest = 0;
    const std::size_t apart = pixelsApart(readImage(screenshot), readImage(rendered), &largest);
    EXPECT_EQ(apart, 0u) << "pixels more than " << kTolerance << "/255 apart (largest difference " << largest << "); render "
                         << args;
}

void writeScript(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

TEST(ViewerWindow, OrbitThenFetchesViewMatchesTheCommandLineRender) {
    // The acceptance script (tests/data/viewer), at a size llvmpipe renders quickly.
    test::TempDir tmp;
    const fs::path script = fs::path(CUBETRACE_VIEWER_DATA) / "orbit_fetches.ctscript";
    const ToolRun v = view("--scene torus --frames 30 --size 160x120 --probe-size 64 --screenshot " + (tmp / "end.png").string() +
                           " --script " + script.string(),
                       tmp);
    ASSERT_EQ(v.code, 0) << v.err;
    EXPECT_NE(v.out.find("fps"), std::string::npos) << v.out;
    const Json j = readJson(tmp / "end.json");
    EXPECT_EQ(j["viewer"]["view"], "fetches");
    // 29 orbit steps of 3 degrees about the target, around the vertical axis: the distance to the
    // target and the height stay, the camera turned.
    expectSameAsRender(tmp / "end.png", tmp, "--debug fetches", "-fetches");
}

TEST(ViewerWindow, ScriptScreenshotMidwayMatchesTheRenderAndTheCameraOrbited) {
    test::TempDir tmp;
    writeScript(tmp / "s.ctscript", "0-9 orbit 9\n5 screenshot " + (tmp / "mid.png").string() + "\n");
    const ToolRun v = view("--scene torus --frames 10 --size 128x96 --probe-size 64 --script " + (tmp / "s.ctscript").string(), tmp);
    ASSERT_EQ(v.code, 0) << v.err;
    // Frames 0..5 applied their orbit before the screenshot: 54 degrees from the scene's view.
    const Json j = readJson(tmp / "mid.json");
    const ToolRun scenes = run(CUBETRACE_CLI_PATH, "render --scene torus --size 8x8 --probe-size 8 --method envmap --out " +
                                                   (tmp / "home.png").string(), tmp);
    ASSERT_EQ(scenes.code, 0) << scenes.err;
    const Json home = readJson(tmp / "home.json");
    const Json& p0 = home["camera"]["position"];
    const Json& p1 = j["camera"]["position"];
    const Json& t = j["camera"]["target"];
    auto angle = [&](const Json& p) { return std::atan2(p[2].get<double>() - t[2].get<double>(), p[0].get<double>() - t[0].get<double>()); };
    double turned = (angle(p0) - angle(p1)) * 180.0 / 3.14159265358979;
    while (turned < 0.0) turned += 360.0;
    EXPECT_NEAR(turned, 54.0, 0.01);
    EXPECT_NEAR(p1[1].get<double>(), p0[1].get<double>(), 1e-5);
    expectSameAsRender(tmp / "mid.png", tmp);
}

TEST(ViewerWindow, MethodProbeAndOptionEditsMatchTheRender) {
    // Switch method and policy mid-run, add a probe, move one: each screenshot's view, rendered
    // by the tool from scratch, must be what the viewer showed after its incremental updates.
    test::TempDir tmp;
    writeScript(tmp / "s.ctscript",
                "0-11 orbit -4\n"
                "2 method cubetrace-dda\n"
                "3 unresolved flag\n"
                "4 screenshot " + (tmp / "dda.png").string() + "\n"
                "5 probe-add 0.8,1.2,1.4\n"
                "7 screenshot " + (tmp / "added.png").string() + "\n"
                "8 probe-move 1 -0.8,1.0,1.5\n"
                "8 method cubetrace\n"
                "9 bounces 1\n"
                "11 screenshot " + (tmp / "moved.png").string() + "\n");
    const ToolRun v = view("--scene occluders --frames 12 --size 128x96 --probe-size 64 --script " + (tmp / "s.ctscript").string(), tmp);
    ASSERT_EQ(v.code, 0) << v.err;
    EXPECT_EQ(readJson(tmp / "dda.json")["method"], "cubetrace-dda");
    // One more than the automatic placement gave.
    EXPECT_EQ(readJson(tmp / "added.json")["probes"].size(), readJson(tmp / "dda.json")["probes"].size() + 1);
    EXPECT_EQ(readJson(tmp / "moved.json")["viewer"]["bounces"], 1);
    for (const char* shot : {"dda.png", "added.png", "moved.png"}) expectSameAsRender(tmp / shot, tmp);
}

TEST(ViewerWindow, TheWindowShowsWhatTheRenderShows) {
    // Through the blit into the window and ImGui's pass (panel hidden, markers off): the
    // window's own pixels, read back before the swap, are the render's.
    test::TempDir tmp;
    writeScript(tmp / "s.ctscript", "0 markers off\n0-3 orbit 7\n1 method cubetrace-linear\n1 bounces 2\n");
    const ToolRun v = view("--scene torus --frames 4 --size 128x96 --probe-size 64 --steps 64 --no-panel --script " +
                               (tmp / "s.ctscript").string() + " --screenshot " + (tmp / "image.png").string() +
                               " --window-screenshot " + (tmp / "window.png").string(),
                           tmp);
    ASSERT_EQ(v.code, 0) << v.err;
    EXPECT_EQ(readJson(tmp / "image.json")["viewer"]["steps"], 64);
    expectSameAsRender(tmp / "image.png", tmp);
    int largest = 0;
    EXPECT_EQ(pixelsApart(readImage(tmp / "window.png"), readImage(tmp / "image.png"), &largest), 0u) << largest;
}

TEST(ViewerWindow, DynamicSceneRebakesEveryFrame) {
    test::TempDir tmp;
    const ToolRun v = view("--scene orbit --frames 6 --size 96x72 --probe-size 32 --screenshot " + (tmp / "o.png").string(), tmp);
    ASSERT_EQ(v.code, 0) << v.err;
    const Json j = readJson(tmp / "o.json");
    // The orbiter moved, so the probes that see it were baked, and of those only the faces it
    // can be seen through (at 32² the placement puts 4 probes, and 7 of their 24 faces see it).
    const int probes = int(j["probes"].size()), baked = j["probes_baked"].get<int>(), faces = j["faces_baked"].get<int>();
    EXPECT_GE(baked, 1);
    EXPECT_LE(baked, probes);
    EXPECT_GE(faces, baked);
    EXPECT_LT(faces, 6 * baked);
    EXPECT_NEAR(j["viewer"]["time_s"].get<double>(), 6.0 / 60.0, 1e-9);
    EXPECT_TRUE(j["time_ms"].contains("bake"));
}

TEST(ViewerWindow, StillSceneKeepsItsProbes) {
    test::TempDir tmp;
    const ToolRun v = view("--scene sphere-room --frames 4 --size 96x72 --probe-size 32 --screenshot " + (tmp / "s.png").string(), tmp);
    ASSERT_EQ(v.code, 0) << v.err;
    const Json j = readJson(tmp / "s.json");
    EXPECT_EQ(j["probes_baked"], 0);
    EXPECT_FALSE(j["time_ms"].contains("bake"));
}

TEST(ViewerWindow, BadScriptsAndFlagsFailWithTheirLine) {
    test::TempDir tmp;
    writeScript(tmp / "bad.ctscript", "0 orbit 5\n\n3 method mirrorball\n");
    ToolRun v = view("--scene torus --frames 5 --size 64x48 --probe-size 32 --script " + (tmp / "bad.ctscript").string(), tmp);
    EXPECT_EQ(v.code, 2);
    EXPECT_NE(v.err.find("bad.ctscript:3:"), std::string::npos) << v.err;
    EXPECT_NE(v.err.find("mirrorball"), std::string::npos) << v.err;
    writeScript(tmp / "syntax.ctscript", "0 orbit\n");
    v = view("--scene torus --frames 5 --script " + (tmp / "syntax.ctscript").string(), tmp);
    EXPECT_EQ(v.code, 2);
    EXPECT_NE(v.err.find("syntax.ctscript:1:"), std::string::npos) << v.err;
    v = view("--scene torus --frames 5 --script " + (tmp / "missing.ctscript").string(), tmp);
    EXPECT_EQ(v.code, 3) << v.err;
    v = view("--scene no-such-scene --frames 1", tmp);
    EXPECT_EQ(v.code, 2) << v.err;
    v = view("--scene torus --probe-size 100 --frames 1", tmp);  // the hierarchy needs a power of two
    EXPECT_EQ(v.code, 2) << v.err;
    EXPECT_NE(v.err.find("power of two"), std::string::npos) << v.err;
    v = view("--scene torus --frames 0 --screenshot " + (tmp / "none.png").string(), tmp);
    EXPECT_EQ(v.code, 2) << v.err;
    writeScript(tmp / "late.ctscript", "5 screenshot " + (tmp / "late.png").string() + "\n");  // the run ends after frame 1
    v = view("--scene torus --frames 2 --size 64x48 --probe-size 32 --script " + (tmp / "late.ctscript").string(), tmp);
    EXPECT_EQ(v.code, 2) << v.err;
    EXPECT_NE(v.err.find("due at frame 5"), std::string::npos) << v.err;
    v = view("--scene torus --window-screenshot " + (tmp / "w.png").string(), tmp);  // no --frames: never written
    EXPECT_EQ(v.code, 2) << v.err;
    writeScript(tmp / "planar.ctscript", "0 orbit 5\n1 method planar\n");  // sphere-room's mirror is curved
    v = view("--scene sphere-room --frames 3 --size 64x48 --probe-size 32 --script " + (tmp / "planar.ctscript").string(), tmp);
    EXPECT_EQ(v.code, 2) << v.err;
    EXPECT_NE(v.err.find("planar.ctscript:2:"), std::string::npos) << v.err;
}

}  // namespace
}  // namespace cubetrace
