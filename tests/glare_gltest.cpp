// Glare (include/cubetrace/glare.h) against exact answers: a convex mirror sphere far from the
// eye (the sun's image where the normal bisects eye and sun, E_sun rho R^2 / (4 d^2)), a flat
// mirror (rho E_sun when the sun's image is in view, 0 behind a blocker), and the built-in trim
// scene against the Embree reference on the same pixels.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>

#include <nlohmann/json.hpp>

#include <glm/gtc/matrix_transform.hpp>

#include <cubetrace/error.h>
#include <cubetrace/glare.h>
#include <cubetrace/image_io.h>
#include <cubetrace/renderer.h>
#include <cubetrace/scene.h>

#include "passes/gpu_scene.h"
#include "scene/builtin_scenes.h"
#include "scene/mesh_builder.h"
#include "testsupport/cli_run.h"
#include "testsupport/gl_fixture.h"
#include "testsupport/temp_dir.h"

namespace cubetrace {
namespace {

class GlareTest : public test::GlTest {};

constexpr glm::vec3 kReflectance{0.8f, 0.7f, 0.6f};
float luminance(glm::vec3 c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }

struct Traced {
    GlareView method, reference;
};

// One frame of `scene` from its camera, its exits from the method and from the reference.
Traced trace(const Scene& scene, RenderOptions options) {
    Renderer renderer(scene, options);
    FrameStats stats;
    FrameCapture capture;
    renderer.render(&stats, &capture);
    return {glareView(scene, scene.camera, capture), glareView(scene, scene.camera, capture, {.reference = true})};
}

Scene mirrorSphereScene(float radius) {
    Scene s;
    s.name = "far mirror sphere";
    s.materials = {{.name = "chrome", .mirror = true, .reflectance = kReflectance}};
    Mesh sphere = makeUvSphere(radius, 256, 128);
    sphere.name = "sphere";
    s.meshes.push_back(std::move(sphere));
    return s;
}

// Where the eye sees the sun in a sphere at the origin: the surface point whose normal bisects
// the directions to the eye and to the sun, projected into the image (pixels from the top-left).
glm::vec2 sunImagePixel(const Camera& camera, float radius, glm::vec3 sun, int width, int height, const Bounds& bounds) {
    glm::vec3 n = glm::normalize(glm::normalize(camera.position) + sun);
    for (int i = 0; i < 20; ++i) {  // the direction to the eye from the point itself, not the centre
        const glm::vec3 p = radius * n;
        n = glm::normalize(glm::normalize(camera.position - p) + sun);
    }
    const glm::vec4 clip = makeCameraUniforms(camera, bounds, width, height).clipFromWorld * glm::vec4(radius * n, 1.0f);
    const glm::vec2 ndc = glm::vec2(clip) / clip.w;
    return {(ndc.x * 0.5f + 0.5f) * float(width), (0.5f - ndc.y * 0.5f) * float(height)};
}

TEST_F(GlareTest, AFarConvexSphereSendsTheFarFieldIlluminanceFromWhereItsNormalBisectsEyeAndSun) {
    // d = 100 R. The sphere fills 80 % of a 128² image, so the sun's image (about 0.1 pixel
    // across) is far smaller than a pixel: only the footprints find it.
    const float radius = 1.0f, d = 100.0f;
    Scene scene = mirrorSphereScene(radius);
    scene.camera = {.position = {0.0f, 0.0f, d}, .target = glm::vec3(0.0f), .fovYDegrees = 1.45f};
    const Traced t = trace(scene, {.width = 128, .height = 128, .probeSize = 64});
    ASSERT_GT(t.method.sky, 7000u);
    const double expected = 100000.0 * luminance(kReflectance) * radius * radius / (4.0 * d * d);
    for (const auto& [az, el] : {std::pair{40.0, 30.0}, std::pair{-120.0, 10.0}, std::pair{10.0, 70.0}, std::pair{200.0, 45.0}}) {
        const Sun sun{.direction = sunDirection(az, el)};
        const glm::vec2 at = sunImagePixel(scene.camera, radius, sun.direction, 128, 128, scene.worldBounds());
        for (const GlareView* view : {&t.method, &t.reference}) {
            const GlareResult g = evaluateGlare(*view, sun);
            const char* which = view == &t.method ? "cubetrace" : "reference";
            // The far-field formula is itself off by O(R / d), 1 %; measured -0.7 .. +0.7 %.
            EXPECT_NEAR(g.illuminanceLx, expected, 0.015 * expected) << which << " sun " << az << "/" << el;
            EXPECT_LE(glm::length(g.pixel - at), 1.0f) << which << " sun " << az << "/" << el << ": at " << g.pixel.x << ","
                                                       << g.pixel.y << ", expected " << at.x << "," << at.y;
            EXPECT_GE(g.pixels, 1u);
            // A point-like image: the pixel it falls in, or two where it straddles their edge.
            EXPECT_LE(g.pixels, 4u) << which;
        }
    }
}

// A 4 x 4 m flat mirror 5 m in front of an eye at the origin that looks at it (-Z).
Scene flatMirrorScene() {
    Scene s;
    s.name = "flat mirror";
    s.materials = {{.name = "chrome", .mirror = true, .reflectance = kReflectance}, {.name = "grey"}};
    Mesh mirror = makeQuad(4.0f, 4.0f);
    mirror.name = "mirror";
    mirror.worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, -5.0f)) *
                             glm::rotate(glm::mat4(1.0f), glm::radians(90.0f), glm::vec3(1, 0, 0));
    s.meshes.push_back(std::move(mirror));
    s.camera = {.position = glm::vec3(0.0f), .target = {0.0f, 0.0f, -1.0f}, .fovYDegrees = 40.0f};
    return s;
}

TEST_F(GlareTest, AFlatMirrorSendsItsReflectanceTimesTheSunUnlessSomethingBlocksThePath) {
    // The sun behind the eye, up and to the right: its image 10 degrees off the line of sight,
    // about 1.7 pixels across (partly covered pixels on its rim).
    const glm::vec3 s = glm::normalize(glm::vec3(0.1f, 0.15f, 1.0f));
    const Sun sun{.direction = s};
    const double expected = 100000.0 * luminance(kReflectance);
    Scene scene = flatMirrorScene();
    {
        const Traced t = trace(scene, {.width = 128, .height = 128, .probeSize = 64});
        for (const GlareView* view : {&t.method, &t.reference}) {
            const GlareResult g = evaluateGlare(*view, sun);
            EXPECT_NEAR(g.illuminanceLx, expected, 0.005 * expected) << (view == &t.method ? "cubetrace" : "reference");
            // Seen from the eye, the image is the sun's own size.
            const double sunSolidAngle = 2.0 * std::numbers::pi * (1.0 - std::cos(glm::radians(0.265)));
            EXPECT_NEAR(g.solidAngleSr, sunSolidAngle, 0.01 * sunSolidAngle);
            const glm::vec3 image = glm::normalize(glm::vec3(s.x, s.y, -s.z));  // s mirrored in the plane z = -5
            EXPECT_GT(glm::dot(g.direction, image), std::cos(glm::radians(0.2f)));
        }
        EXPECT_EQ(t.method.thin, 0u) << "a flat mirror many pixels across";
        // A sun whose image falls outside the mirror sends nothing.
        EXPECT_EQ(evaluateGlare(t.method, {.direction = glm::normalize(glm::vec3(0.8f, 0.1f, 1.0f))}).illuminanceLx, 0.0);
        // A smaller sun is as bright in the mirror (the same illuminance, a smaller disk), down to
        // the floor below which the footprints' float precision would set the figure: 1e-6
        // degrees gave inf (1 - cos r cancelled), 1e-4 read 95 % too bright.
        for (const double diameter : {kMinSunDiameterDegrees, 0.1}) {
            const double small = evaluateGlare(t.method, {.direction = s, .diameterDegrees = diameter}).illuminanceLx;
            EXPECT_NEAR(small, expected, 0.02 * expected) << diameter;
        }
        EXPECT_THROW(evaluateGlare(t.method, {.direction = s, .diameterDegrees = 0.5 * kMinSunDiameterDegrees}), Error);
    }
    // A box on the path from the mirror to the sun, behind the eye (out of its view).
    Mesh blocker = makeBox(glm::vec3(0.3f));
    blocker.name = "blocker";
    blocker.material = 1;
    const glm::vec3 onMirror = glm::vec3(s.x, s.y, -s.z) * (5.0f / s.z);
    blocker.worldFromObject = glm::translate(glm::mat4(1.0f), onMirror + 6.0f * s);
    scene.meshes.push_back(std::move(blocker));
    for (const std::string method : {"cubetrace", "exact"}) {
        const Traced t = trace(scene, {.width = 128, .height = 128, .probeSize = 64, .method = method});
        EXPECT_EQ(evaluateGlare(t.method, sun).illuminanceLx, 0.0) << method;
        EXPECT_EQ(evaluateGlare(t.reference, sun).illuminanceLx, 0.0);
        EXPECT_GT(t.method.blocked, 0u);
    }
}

TEST_F(GlareTest, APeriscopeOfTwoFlatMirrorsSendsTheProductOfTheirReflectances) {
    // The eye looks down -Z at mirror A (turned 45 degrees: it sends the view to +X), which
    // shows mirror B (turned back: it sends the view to +Z, past the eye's side). Every path
    // that leaves the scene bounced once more, so its footprint comes from the corners of the
    // family and its reflectance from both mirrors.
    const glm::vec3 rhoA = kReflectance, rhoB{0.9f, 0.5f, 0.9f};
    Scene s;
    s.name = "periscope";
    s.materials = {{.name = "a", .mirror = true, .reflectance = rhoA}, {.name = "b", .mirror = true, .reflectance = rhoB}};
    auto mirror = [](float size, glm::vec3 at, float yaw) {
        Mesh m = makeQuad(size, size);
        m.worldFromObject = glm::translate(glm::mat4(1.0f), at) * glm::rotate(glm::mat4(1.0f), glm::radians(yaw), glm::vec3(0, 1, 0)) *
                            glm::rotate(glm::mat4(1.0f), glm::radians(90.0f), glm::vec3(1, 0, 0));
        return m;
    };
    s.meshes = {mirror(3.0f, {0.0f, 0.0f, -5.0f}, 45.0f), mirror(5.0f, {5.0f, 0.0f, -5.0f}, -45.0f)};
    s.meshes[0].name = "a";
    s.meshes[1].name = "b";
    s.meshes[1].material = 1;
    s.camera = {.position = glm::vec3(0.0f), .target = {0.0f, 0.0f, -1.0f}, .fovYDegrees = 30.0f};
    const Traced t = trace(s, {.width = 128, .height = 128, .probeSize = 64});
    const Sun sun{.direction = glm::normalize(glm::vec3(0.05f, 0.08f, 1.0f))};
    const double expected = 100000.0 * luminance(rhoA * rhoB);
    for (const GlareView* view : {&t.method, &t.reference}) {
        const GlareResult g = evaluateGlare(*view, sun);
        EXPECT_NEAR(g.illuminanceLx, expected, 0.005 * expected) << (view == &t.method ? "cubetrace" : "reference");
        ASSERT_EQ(g.byBounces.size(), 1u);
        EXPECT_EQ(g.byBounces.begin()->first, 1) << "every path bounced off B";
    }
}

TEST_F(GlareTest, ALampSeenInAFlatMirrorFallsOffWithTheUnfoldedPathAndOnlyWhatLiesBeforeItBlocksIt) {
    // A lamp behind the eye, up and to the right. Seen in the plane z = -5 it is its mirror
    // image P' = (x, y, -10 - z): the illuminance at the eye is I rho / |P' - eye|^2.
    const glm::vec3 lampAt{0.6f, 0.9f, 2.0f};
    const glm::vec3 image{lampAt.x, lampAt.y, -10.0f - lampAt.z};
    const glm::vec3 onMirror = image * (5.0f / -image.z);  // where the eye sees it
    PunctualLight lamp{.name = "lamp", .position = lampAt, .intensity = 1000.0f};
    const double expected = 1000.0 * luminance(kReflectance) / double(glm::dot(image, image));
    Scene scene = flatMirrorScene();
    auto figure = [&](const Scene& s, const PunctualLight& l, const std::string& method = "cubetrace") {
        const Traced t = trace(s, {.width = 128, .height = 128, .probeSize = 64, .method = method});
        const GlareResult a = evaluateLampGlare(t.method, l), b = evaluateLampGlare(t.reference, l);
        EXPECT_EQ(a.illuminanceLx, b.illuminanceLx) << "straight paths: the same tubes, the same segments";
        return a;
    };
    const GlareResult g = figure(scene, lamp);
    EXPECT_NEAR(g.illuminanceLx, expected, 1e-3 * expected);
    EXPECT_EQ(g.pixels, 1u) << "a point is in one pixel's tube";
    // On the edge between two pixels (x = 0: the image's middle, 128 pixels wide), in one of
    // them: each pixel's model found it a few thousandths of a pixel inside, and both took it.
    PunctualLight onEdge = lamp;
    onEdge.position.x = 0.0f;
    const glm::vec3 edgeImage{0.0f, lampAt.y, image.z};
    const GlareResult e = figure(scene, onEdge);
    EXPECT_EQ(e.pixels, 1u);
    EXPECT_NEAR(e.illuminanceLx, 1000.0 * luminance(kReflectance) / double(glm::dot(edgeImage, edgeImage)), 1e-3 * expected);
    EXPECT_GT(glm::dot(g.direction, glm::normalize(image)), std::cos(glm::radians(0.3f)));
    // A spot aimed at where the eye sees it shines in full; turned away, not at all.
    PunctualLight spot = lamp;
    spot.spot = true;
    spot.innerConeRadians = 0.1f;
    spot.outerConeRadians = 0.2f;
    spot.direction = glm::normalize(onMirror - lampAt);
    EXPECT_NEAR(figure(scene, spot).illuminanceLx, expected, 1e-3 * expected);
    spot.direction = -spot.direction;
    EXPECT_EQ(figure(scene, spot).illuminanceLx, 0.0);
    // A box beyond the lamp, on the same line, hides nothing; a box between mirror and lamp does.
    Mesh box = makeBox(glm::vec3(0.2f));
    box.name = "box";
    box.material = 1;
    const glm::vec3 along = glm::normalize(lampAt - onMirror);
    Scene beyond = scene;
    box.worldFromObject = glm::translate(glm::mat4(1.0f), lampAt + 1.0f * along);
    beyond.meshes.push_back(box);
    EXPECT_NEAR(figure(beyond, lamp, "exact").illuminanceLx, expected, 1e-3 * expected);
    Scene between = scene;
    box.worldFromObject = glm::translate(glm::mat4(1.0f), lampAt - 2.0f * along);
    between.meshes.push_back(box);
    EXPECT_EQ(figure(between, lamp, "exact").illuminanceLx, 0.0);
    EXPECT_EQ(figure(between, lamp).illuminanceLx, 0.0);
}

TEST_F(GlareTest, ALampSeenInAFarConvexSphereSpreadsLikeTheSunAtItsDistance) {
    // The sphere reflects a point lamp at distance D from it like the sun's beam spread over
    // R^2 / 4: E = I rho (R^2 / 4) / (d^2 D^2) for d, D >> R, with the far-field error O(R/d + R/D).
    const float radius = 1.0f, d = 100.0f, lampDistance = 200.0f;
    Scene scene = mirrorSphereScene(radius);
    scene.camera = {.position = {0.0f, 0.0f, d}, .target = glm::vec3(0.0f), .fovYDegrees = 1.45f};
    const Traced t = trace(scene, {.width = 128, .height = 128, .probeSize = 64});
    const glm::vec3 towardLamp = sunDirection(40.0, 30.0);
    const PunctualLight lamp{.name = "lamp", .position = lampDistance * towardLamp, .intensity = 1.0e6f};
    const double expected = 1.0e6 * luminance(kReflectance) * radius * radius / (4.0 * d * d * lampDistance * lampDistance);
    for (const GlareView* view : {&t.method, &t.reference}) {
        const GlareResult g = evaluateLampGlare(*view, lamp);
        EXPECT_NEAR(g.illuminanceLx, expected, 0.02 * expected) << (view == &t.method ? "cubetrace" : "reference");
        EXPECT_EQ(g.pixels, 1u);
    }
}

TEST_F(GlareTest, TheTrimSceneAgreesWithTheReferenceOnEverySunAndTheWorstCell) {
    Scene scene = makeBuiltinScene("trim").value();
    const Traced t = trace(scene, {.width = 192, .height = 144, .probeSize = 128});
    ASSERT_GT(t.method.sky, 100u);
    ASSERT_GT(t.method.blocked, 50u) << "the windscreen frame and the roof block some paths";
    // Curved parts under two pixels across, whose footprints take them as flat: counted, and
    // fewer in a finer frame.
    const Traced coarse = trace(scene, {.width = 64, .height = 48, .probeSize = 64});
    EXPECT_GT(coarse.method.thin, t.method.thin);
    double worst = 0.0, worstReference = 0.0;
    glm::ivec2 cell{-1}, cellReference{-1};
    int withGlare = 0;
    for (int az = 0; az < 360; az += 30) {
        for (int el = 5; el <= 85; el += 10) {
            const Sun sun{.direction = sunDirection(az, el)};
            const GlareResult a = evaluateGlare(t.method, sun), b = evaluateGlare(t.reference, sun);
            if (b.illuminanceLx > 0.0) ++withGlare;
            EXPECT_NEAR(a.illuminanceLx, b.illuminanceLx, 0.01 * b.illuminanceLx + 1e-3) << "sun " << az << "/" << el;
            if (a.illuminanceLx > worst) worst = a.illuminanceLx, cell = {az, el};
            if (b.illuminanceLx > worstReference) worstReference = b.illuminanceLx, cellReference = {az, el};
        }
    }
    EXPECT_GT(withGlare, 10) << "the chrome reflects the sun into the eye from many sun positions";
    EXPECT_GT(worstReference, 0.0);
    EXPECT_NEAR(worst, worstReference, 0.01 * worstReference);
    EXPECT_EQ(cell, cellReference);
}

// ---- the command ------------------------------------------------------------------------------

nlohmann::json readJson(const std::filesystem::path& p) {
    std::ifstream in(p);
    return nlohmann::json::parse(in);
}

TEST_F(GlareTest, TheCommandWritesItsFilesAndItsWorstCaseAgreesWithTheReference) {
    test::TempDir dir;
    const test::CliRun r = test::runCli("glare --scene trim --size 192x144 --probe-size 64 --sun-sweep 0:360:30,0:90:15 --reference "
                                        "--out-dir " + dir.path().string());
    ASSERT_EQ(r.code, 0) << r.err;
    for (const char* f : {"glare.png", "glare.json", "glare_map.svg", "glare.csv"}) EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
    const Image png = readImage(dir / "glare.png");
    EXPECT_EQ(png.width, 192);
    EXPECT_EQ(png.height, 144);
    const nlohmann::json j = readJson(dir / "glare.json");
    for (const char* key : {"azimuth", "elevation", "eye", "illuminance_lx"}) {
        EXPECT_TRUE(j["worst"].contains(key)) << key;
        EXPECT_TRUE(j["reference_worst"].contains(key)) << key;
    }
    const double worst = j["worst"]["illuminance_lx"], reference = j["reference_worst"]["illuminance_lx"];
    EXPECT_GT(reference, 0.0);
    EXPECT_NEAR(worst, reference, 0.01 * reference);
    EXPECT_EQ(j["worst"]["azimuth"], j["reference_worst"]["azimuth"]);
    EXPECT_EQ(j["worst"]["elevation"], j["reference_worst"]["elevation"]);
    ASSERT_EQ(j["suns"].size(), 12u * 7u);
    const nlohmann::json& first = j["suns"][0]["eyes"][0];
    for (const char* key : {"illuminance_lx", "pixels", "solid_angle_sr", "direction", "view_angles_deg", "mirrors", "bounces", "reference"})
        EXPECT_TRUE(first.contains(key)) << key;
    // trim's streetlight, seen in the chrome, with the reference's figure beside it.
    ASSERT_EQ(j["lamps"].size(), 1u);
    const nlohmann::json& lamp = j["lamps"][0]["eyes"][0];
    EXPECT_EQ(j["lamps"][0]["name"], "streetlight");
    EXPECT_GT(lamp["illuminance_lx"].get<double>(), 0.0);
    EXPECT_NEAR(lamp["illuminance_lx"].get<double>(), lamp["reference"]["illuminance_lx"].get<double>(),
                0.01 * lamp["reference"]["illuminance_lx"].get<double>());
    // The CSV: a header and a row per sun position and eye.
    std::ifstream csv(dir / "glare.csv");
    std::string line;
    int lines = 0;
    while (std::getline(csv, line)) ++lines;
    EXPECT_EQ(lines, 1 + 12 * 7);
    EXPECT_NE(r.out.find("reference worst"), std::string::npos) << r.out;
}

TEST_F(GlareTest, TheCommandTracesEveryEyeOfAnEyeBox) {
    test::TempDir dir;
    const std::string eyes = (dir / "eyes.txt").string();
    std::ofstream(eyes) << "-0.37,1.2,0.3\n-0.3,1.25,0.25\n";
    const test::CliRun r = test::runCli("glare --scene trim --size 96x72 --probe-size 32 --sun 190,25 --eyes " + eyes +
                                        " --out-dir " + dir.path().string());
    ASSERT_EQ(r.code, 0) << r.err;
    const nlohmann::json j = readJson(dir / "glare.json");
    EXPECT_EQ(j["eyes"].size(), 2u);
    ASSERT_EQ(j["suns"].size(), 1u);
    EXPECT_EQ(j["suns"][0]["eyes"].size(), 2u);
    EXPECT_FALSE(std::filesystem::exists(dir / "glare_map.svg")) << "one sun position: no map";
}

TEST_F(GlareTest, TheCommandRefusesWhatItCannotAnswer) {
    test::TempDir dir;
    const std::string out = " --size 32x24 --probe-size 16 --out-dir " + dir.path().string();
    for (const std::string args : {"--method envmap", "--sun 0,30 --sun-sweep 0:90:30,0:90:30", "--sun 0,95", "--sun-lux -1",
                                    "--sun-diameter 0", "--eye 0,1,0 --eyes /nonexistent"}) {
        const test::CliRun r = test::runCli("glare --scene trim " + args + out);
        EXPECT_EQ(r.code, 2) << args << ": " << r.err;
        EXPECT_NE(r.err.find("error"), std::string::npos) << args;
    }
    const test::CliRun missing = test::runCli("glare --scene trim --eyes /nonexistent/eyes.txt" + out);
    EXPECT_EQ(missing.code, 3) << missing.err;
}

}  // namespace
}  // namespace cubetrace
