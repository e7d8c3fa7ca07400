// Incremental scene updates (what the viewer does on every edit): a frame after meshesChanged
// or setProbes must show exactly what a renderer built from scratch on the edited scene shows,
// while baking only the probes the edit made stale. And the GPU ray counts must agree with the
// per-pixel readback they stand in for.
#include <algorithm>
#include <cctype>
#include <cstddef>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include <cubetrace/error.h>
#include <cubetrace/renderer.h>
#include <cubetrace/scene.h>

#include "methods/method.h"
#include "scene/builtin_scenes.h"
#include "scene/mesh_builder.h"
#include "testsupport/gl_fixture.h"

namespace cubetrace {
namespace {

class RendererUpdatesGlTest : public test::GlTest {};

std::size_t meshIndex(const Scene& scene, std::string_view name) {
    for (std::size_t i = 0; i < scene.meshes.size(); ++i)
        if (scene.meshes[i].name == name) return i;
    ADD_FAILURE() << "no mesh " << name;
    return 0;
}

RenderOptions smallOptions() {
    return {.width = 64, .height = 64, .probeSize = 64, .rebakeEveryFrame = false};
}

Image freshRender(const Scene& scene, const RenderOptions& options) {
    Renderer renderer(scene, options);
    return renderer.render();
}

/// A frame with its stats and per-pixel capture.
struct Frame {
    Image image;
    FrameStats stats;
    FrameCapture capture;
};

Frame frameOf(Renderer& renderer) {
    Frame f;
    f.image = renderer.render(&f.stats, &f.capture);
    return f;
}

/// The frame a renderer made anew on `scene` draws: what an updated one must match.
Frame freshFrame(const Scene& scene, const RenderOptions& options) {
    Renderer renderer(scene, options);
    return frameOf(renderer);
}

/// Two frames alike: the same picture and the same per-pixel outcome.
void expectSameFrame(const Frame& a, const Frame& b) {
    EXPECT_TRUE(a.image.rgba == b.image.rgba);
    EXPECT_TRUE(a.capture.info == b.capture.info);
}

/// The first material of the scene that is a mirror (or is not one).
std::size_t firstMaterial(const Scene& scene, bool mirror) {
    std::size_t m = 0;
    while (scene.materials.at(m).mirror != mirror) ++m;
    return m;
}

/// `mesh` named, with `material`, moved to `at`.
Mesh placed(Mesh mesh, std::string name, int material, glm::vec3 at) {
    mesh.name = std::move(name);
    mesh.material = material;
    mesh.worldFromObject = glm::translate(glm::mat4(1.0f), at);
    return mesh;
}

TEST_F(RendererUpdatesGlTest, StillSceneBakesOnceThenReusesTheProbes) {
    const Scene scene = loadScene("torus");
    Renderer renderer(scene, smallOptions());
    FrameStats first, second;
    const Image a = renderer.render(&first);
    const Image b = renderer.render(&second);
    const std::size_t probes = renderer.probeCenters().size();
    ASSERT_GE(probes, 1u);
    EXPECT_EQ(first.probesBaked, probes);
    EXPECT_EQ(first.facesBaked, 6 * probes);
    EXPECT_EQ(second.probesBaked, 0u);
    EXPECT_EQ(second.facesBaked, 0u);
    const auto hasPass = [](const FrameStats& s, std::string_view name) {
        return std::any_of(s.timeMs.begin(), s.timeMs.end(), [&](const auto& t) { return t.first == name; });
    };
    EXPECT_TRUE(hasPass(first, "bake"));
    EXPECT_FALSE(hasPass(second, "bake"));
    EXPECT_EQ(a.rgba, b.rgba);
    renderer.invalidateProbes();
    FrameStats third;
    renderer.render(&third);
    EXPECT_EQ(third.probesBaked, probes);
}

TEST_F(RendererUpdatesGlTest, MovingAnObjectRebakesAndMatchesAFreshRenderer) {
    // cubetrace rebuilds only the BVH part that holds the box (not the mirrors' part), exact its
    // one BVH; both keep their textures. Automatic probes follow the mirrors only: the box's
    // move re-bakes them where they are, so the fresh renderer gets the same centres.
    for (const char* method : {"cubetrace", "exact"}) {
        SCOPED_TRACE(method);
        Scene scene = builtin::makeOrbitScene(0.0f);
        RenderOptions options = smallOptions();
        options.method = method;
        Renderer renderer(scene, options);
        renderer.render();
        const std::vector<glm::vec3> placed = renderer.probeCenters();
        builtin::setOrbitTime(scene, 1.7f);
        renderer.meshesChanged({meshIndex(scene, builtin::kOrbitMovingName)});
        FrameStats stats;
        const Image moved = renderer.render(&stats);
        EXPECT_EQ(renderer.probeCenters(), placed);
        // Every probe sees the orbiter, each through some of its faces only: those re-bake.
        const bool probes = std::string_view(method) == "cubetrace";
        EXPECT_EQ(stats.probesBaked, probes ? placed.size() : 0u);
        if (probes) {
            EXPECT_GE(stats.facesBaked, placed.size());
            EXPECT_LT(stats.facesBaked, 6 * placed.size());
        }
        options.probes = placed;
        EXPECT_EQ(moved.rgba, freshRender(scene, options).rgba);
    }
}

TEST_F(RendererUpdatesGlTest, MovingTheMirrorKeepsProbesThatLeaveItOut) {
    // With self = exact the probes leave every mirror out: moving one changes its BVH and the
    // G-buffer, but no probe's content. Fixed probe centres, so none follows the mirror.
    Scene scene = loadScene("sphere-room");
    RenderOptions options = smallOptions();
    options.probes = {glm::vec3(0.0f, 1.0f, 1.5f)};
    Renderer renderer(scene, options);
    renderer.render();
    Mesh& mirror = scene.meshes[meshIndex(scene, builtin::kSphereRoomMirrorName)];
    mirror.worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(0.4f, 0.2f, 0.0f)) * mirror.worldFromObject;
    renderer.meshesChanged({meshIndex(scene, builtin::kSphereRoomMirrorName)});
    FrameStats stats;
    const Image moved = renderer.render(&stats);
    EXPECT_EQ(stats.probesBaked, 0u);
    EXPECT_EQ(moved.rgba, freshRender(scene, options).rgba);
}

// Every method must pick up a moved mirror: its BVHs, its plane (planar), its proxy box
// (parallax), and the paths and self-reflection rules of cubemap tracing.
struct MethodCase {
    std::string method, scene, path = "fragment", self = "exact";
};
void PrintTo(const MethodCase& c, std::ostream* os) { *os << c.method << " on " << c.scene << ", " << c.path << ", self " << c.self; }

class RendererUpdatesEveryMethodGlTest : public test::GlTest, public ::testing::WithParamInterface<MethodCase> {};

std::vector<MethodCase> everyMethod() {
    std::vector<MethodCase> out;
    for (const MethodInfo& m : reflectionMethods())
        out.push_back({std::string(m.name), m.name == "planar" ? "planar" : "torus"});
    out.push_back({"cubetrace", "torus", "compute"});
    out.push_back({"cubetrace", "torus", "fragment", "probe"});
    return out;
}

TEST_P(RendererUpdatesEveryMethodGlTest, MovedAndTurnedMirrorMatchesAFreshRenderer) {
    const MethodCase& c = GetParam();
    Scene scene = loadScene(c.scene);
    RenderOptions options = smallOptions();
    options.method = c.method;
    options.path = c.path;
    options.self = c.self;
    Renderer renderer(scene, options);
    renderer.render();
    std::size_t mirror = 0;
    while (!scene.isMirror(scene.meshes[mirror])) ++mirror;
    Mesh& m = scene.meshes[mirror];
    // Turned about its own centre and moved: the bounds, the plane and the BVH all change.
    const glm::vec3 center = scene.worldBounds(m).center();
    m.worldFromObject = glm::translate(glm::mat4(1.0f), center + glm::vec3(0.3f, 0.2f, -0.1f)) *
                        glm::rotate(glm::mat4(1.0f), glm::radians(20.0f), glm::vec3(0, 1, 0)) *
                        glm::scale(glm::mat4(1.0f), glm::vec3(1.3f)) * glm::translate(glm::mat4(1.0f), -center) * m.worldFromObject;
    renderer.meshesChanged({mirror});
    EXPECT_EQ(renderer.render().rgba, freshRender(scene, options).rgba);
}

INSTANTIATE_TEST_SUITE_P(All, RendererUpdatesEveryMethodGlTest, ::testing::ValuesIn(everyMethod()),
                         [](const ::testing::TestParamInfo<MethodCase>& info) {
                             std::string name = info.param.method + "_" + info.param.path + "_" + info.param.self;
                             for (char& ch : name)
                                 if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                             return name;
                         });

TEST_F(RendererUpdatesGlTest, AProbeMovedOutAndBackGivesTheFirstFrameAgain) {
    // The far plane follows the box around the scene and the probes: it grows while a probe is
    // far out and must shrink back, or cubetrace-linear (whose steps divide the far plane) and
    // every later bake would differ from a fresh renderer.
    const Scene scene = loadScene("torus");
    RenderOptions options = smallOptions();
    options.method = "cubetrace-linear";
    options.probes = {builtin::kTorusCenter};
    Renderer renderer(scene, options);
    const Image first = renderer.render();
    renderer.setProbes({builtin::kTorusCenter + glm::vec3(0.0f, 0.0f, 40.0f)});
    renderer.render();
    renderer.setProbes(options.probes);
    FrameStats stats;
    EXPECT_EQ(renderer.render(&stats).rgba, first.rgba);
    EXPECT_EQ(stats.probesBaked, 1u);
}

TEST_F(RendererUpdatesGlTest, ResizeMatchesARendererMadeAtThatSize) {
    const Scene scene = loadScene("torus");
    RenderOptions options = smallOptions();
    Renderer renderer(scene, options);
    renderer.render();
    renderer.resize(48, 40);
    FrameStats stats;
    const Image resized = renderer.render(&stats);
    EXPECT_EQ(resized.width, 48);
    EXPECT_EQ(resized.height, 40);
    EXPECT_EQ(stats.probesBaked, 0u);  // the probes do not depend on the image size
    options.width = 48;
    options.height = 40;
    EXPECT_EQ(resized.rgba, freshRender(scene, options).rgba);
    EXPECT_THROW(renderer.resize(0, 10), Error);
}

TEST_F(RendererUpdatesGlTest, AMeshThatLeavesPartOfAnOpenSceneLeavesTheProbesContentsBox) {
    // The walks take a ray past the box of what the probes hold as leaving the scene. Kept from
    // the bakes before a partial one, that box kept a moved box's old place, 13 m off, and rays
    // toward it that leave the scene came out unknown (behind every layer) instead of sky.
    Scene scene;
    scene.name = "open-floor";
    scene.materials.push_back({.name = "grey", .baseColor = glm::vec4(0.6f, 0.6f, 0.6f, 1.0f)});
    scene.materials.push_back({.name = "chrome", .mirror = true});
    scene.meshes = {placed(makeQuad(4.0f, 40.0f), "mirror-floor", 1, {0.0f, -1.0f, -10.0f}),
                    placed(makeBox(glm::vec3(0.5f)), "a", 0, {0.0f, 0.0f, -2.0f}),
                    placed(makeBox(glm::vec3(0.5f)), "b", 0, {0.0f, 0.0f, -15.0f})};
    scene.camera = {.position = {0.0f, 1.5f, 3.0f}, .target = {0.0f, -1.0f, -6.0f}, .fovYDegrees = 60.0f};
    validateScene(scene);
    RenderOptions options = smallOptions();
    options.probes = {glm::vec3(0.0f)};
    options.layers = 1;
    options.unresolved = "flag";
    Renderer renderer(scene, options);
    renderer.render();
    const std::size_t b = meshIndex(scene, "b");
    scene.meshes[b].worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(1.5f, 0.0f, 1.0f));
    renderer.meshesChanged({b});
    const Frame after = frameOf(renderer), fresh = freshFrame(scene, options);
    EXPECT_LT(after.stats.facesBaked, 6u) << "a partial bake, as the test means";
    EXPECT_EQ(after.stats.rays.unresolved, fresh.stats.rays.unresolved);
    EXPECT_TRUE(after.image.rgba == fresh.image.rgba);
}

TEST_F(RendererUpdatesGlTest, AMirrorAroundAProbeThatMovesRebakesItsSilhouettes) {
    // --self probe leaves a mirror that holds the probe out of its bake, but the silhouette
    // pass's exact rays still meet it: moved, and still around the probe, it made no face stale,
    // and the flags kept its old place.
    Scene scene;
    scene.name = "inside-a-mirror";
    scene.materials.push_back({.name = "grey", .baseColor = glm::vec4(0.7f, 0.7f, 0.7f, 1.0f)});
    scene.materials.push_back({.name = "chrome", .mirror = true});
    scene.meshes = {placed(makeQuad(20.0f, 20.0f), "floor", 0, {0.0f, -5.0f, 0.0f}),
                    placed(makeBox(glm::vec3(0.15f)), "box", 0, {0.0f, 0.0f, -0.9f}),
                    placed(makeUvSphere(1.2f, 48, 24), "mirror-sphere", 1, glm::vec3(0.0f))};
    scene.camera = {.position = {0.1f, 0.3f, 0.9f}, .target = {0.0f, -0.2f, -1.0f}, .fovYDegrees = 90.0f};
    validateScene(scene);
    RenderOptions options = smallOptions();
    options.probeSize = 32;
    options.self = "probe";
    options.unresolved = "flag";
    options.probes = {glm::vec3(0.0f)};
    Renderer renderer(scene, options);
    renderer.render();
    scene.meshes[2].worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(0.3f, 0.0f, 0.0f));
    renderer.meshesChanged({2});
    const Frame after = frameOf(renderer);
    EXPECT_EQ(after.stats.facesBaked, 6u);
    expectSameFrame(after, freshFrame(scene, options));
}

TEST_F(RendererUpdatesGlTest, AMeshThatStopsBeingAMirrorIsTakenOutOfTheMirrors) {
    // Two mirror spheres that see each other; one is given a grey material and reported through
    // meshesChanged. It stayed in the mirrors' BVH, so the other's rays still bounced off it:
    // a new material or mirror status now rebuilds what depends on the mirrors, as sceneChanged.
    Scene scene = loadScene("sphere-room");
    std::size_t mirror = 0;
    while (!scene.isMirror(scene.meshes[mirror])) ++mirror;
    Mesh second = scene.meshes[mirror];
    second.name = "second mirror";
    second.worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(1.1f, 0.0f, 0.0f)) * second.worldFromObject;
    scene.meshes.push_back(second);
    validateScene(scene);
    RenderOptions options = smallOptions();
    Renderer renderer(scene, options);
    renderer.render();
    const std::size_t grey = firstMaterial(scene, false);
    scene.meshes.back().material = int(grey);
    renderer.meshesChanged({scene.meshes.size() - 1});
    expectSameFrame(frameOf(renderer), freshFrame(scene, options));
}

TEST_F(RendererUpdatesGlTest, ChangedMaterialValuesMatchAFreshRenderer) {
    // A material editor: a wall's colour and the mirror's reflectance changed in place, then a
    // material made a mirror (which falls back to sceneChanged): each frame as a fresh renderer's.
    Scene scene = loadScene("torus");
    const RenderOptions options = smallOptions();
    Renderer renderer(scene, options);
    const Frame before = frameOf(renderer);
    const std::size_t grey = firstMaterial(scene, false), mirror = firstMaterial(scene, true);
    scene.materials[grey].baseColor = glm::vec4(0.9f, 0.1f, 0.2f, 1.0f);
    scene.materials[mirror].reflectance = glm::vec3(0.5f, 0.6f, 0.9f);
    renderer.materialsChanged();
    const Frame after = frameOf(renderer);
    EXPECT_FALSE(after.image.rgba == before.image.rgba);
    expectSameFrame(after, freshFrame(scene, options));
    EXPECT_EQ(after.stats.probesBaked, renderer.probeCenters().size()) << "the probes' radiance holds the colours";

    scene.materials[grey].mirror = true;
    renderer.materialsChanged();
    expectSameFrame(frameOf(renderer), freshFrame(scene, options));
}

TEST_F(RendererUpdatesGlTest, AMeshAddedAndReportedThroughMeshesChangedMatchesAFreshRenderer) {
    // The GPU scene held one mesh fewer: meshesChanged took the new mesh's bounds from it and
    // threw std::out_of_range. A new mesh count is sceneChanged's work.
    Scene scene = loadScene("torus");
    const RenderOptions options = smallOptions();
    Renderer renderer(scene, options);
    renderer.render();
    const std::size_t grey = firstMaterial(scene, false);
    scene.meshes.push_back(placed(makeUvSphere(0.3f, 12, 8), "added ball", int(grey), glm::vec3(0.8f, 0.6f, 0.4f)));
    renderer.meshesChanged({scene.meshes.size() - 1});
    expectSameFrame(frameOf(renderer), freshFrame(scene, options));
}

TEST_F(RendererUpdatesGlTest, AFailedSceneChangedLeavesTheRendererAsItWas) {
    // Too many scene probes: sceneChanged refuses them before dropping anything. It used to
    // drop the probes first, and every later frame failed with an internal error.
    Scene scene = loadScene("torus");
    const RenderOptions options = smallOptions();
    Renderer renderer(scene, options);
    const Image before = renderer.render();
    const std::vector<glm::vec3> probes = scene.probes;
    scene.probes.assign(std::size_t(kMaxProbes) + 1, glm::vec3(0.0f, 1.0f, 0.0f));
    EXPECT_THROW(renderer.sceneChanged(), Error);
    scene.probes = probes;
    EXPECT_TRUE(renderer.render().rgba == before.rgba);
}

TEST_F(RendererUpdatesGlTest, TooManyProbesAreAUsageError) {
    const Scene scene = loadScene("torus");
    RenderOptions options = smallOptions();
    options.probes.assign(std::size_t(kMaxProbes) + 1, builtin::kTorusCenter);
    try {
        Renderer renderer(scene, options);
        FAIL() << "expected a usage error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Usage);
        EXPECT_NE(std::string(e.what()).find("at most"), std::string::npos) << e.what();
    }
    options.probes.assign(40, builtin::kTorusCenter);
    options.probeSize = 2048;  // 40 x 6 x 2048² texels: far past the memory budget
    EXPECT_THROW(validateRenderOptions(options), Error);
    options.probes.resize(1);
    Renderer renderer(scene, smallOptions());
    const std::vector<glm::vec3> placed = renderer.probeCenters();
    EXPECT_THROW(renderer.setProbes(std::vector<glm::vec3>(300, builtin::kTorusCenter)), Error);
    EXPECT_EQ(renderer.probeCenters(), placed);  // unchanged
    EXPECT_TRUE(renderer.options().probes.empty());  // still automatic placement
}

TEST_F(RendererUpdatesGlTest, MovingOneProbeBakesOnlyThatOne) {
    const Scene scene = loadScene("occluders");
    RenderOptions options = smallOptions();
    options.probes = {glm::vec3(0.0f, 1.2f, 0.0f), glm::vec3(0.0f, 1.2f, 1.6f)};
    Renderer renderer(scene, options);
    FrameStats first;
    renderer.render(&first);
    EXPECT_EQ(first.probesBaked, 2u);
    options.probes[1] = glm::vec3(0.5f, 1.4f, 1.7f);
    renderer.setProbes(options.probes);
    FrameStats stats;
    const Image image = renderer.render(&stats);
    EXPECT_EQ(stats.probesBaked, 1u);
    EXPECT_EQ(renderer.probeCenters(), options.probes);
    EXPECT_EQ(image.rgba, freshRender(scene, options).rgba);
    // A third probe: a new set, all baked.
    options.probes.push_back(glm::vec3(-1.5f, 1.0f, 1.0f));
    renderer.setProbes(options.probes);
    renderer.render(&stats);
    EXPECT_EQ(stats.probesBaked, 3u);
}

class RendererRayCountsGlTest : public test::GlTest, public ::testing::WithParamInterface<std::string> {};

TEST_P(RendererRayCountsGlTest, GpuRayCountsMatchThePerPixelReadback) {
    const Scene scene = loadScene("occluders");
    RenderOptions options = smallOptions();
    options.unresolved = "flag";  // leave some rays unresolved
    options.path = GetParam();    // compute: the counts read what the method's dispatch stored
    Renderer renderer(scene, options);
    FrameStats stats;
    FrameCapture capture;
    renderer.render(&stats, &capture);
    RayCounts expected;
    expected.bytes = 0;
    for (std::size_t i = 0; i < capture.normal.size(); ++i) {
        if (capture.normal[i].w <= 0.5f) continue;
        ++expected.mirror;
        const RayInfo info = unpackRayInfo(capture.info[i].y);
        expected.hit += info.status == RayStatus::Hit;
        expected.sky += info.status == RayStatus::Sky;
        expected.unresolved += info.status == RayStatus::Unresolved;
        expected.fallback += info.fallback;
        ++expected.unknownReasons[std::size_t(info.why)];
        // Every ray the probes left unknown says why, and no other ray does.
        EXPECT_EQ(info.why != UnknownReason::None, info.status == RayStatus::Unresolved || info.fallback) << "pixel " << i;
        expected.fetches += capture.info[i].x;
        expected.fetchesMax = std::max<std::uint64_t>(expected.fetchesMax, capture.info[i].x);
        *expected.bytes += capture.info[i].z;
    }
    ASSERT_GT(expected.mirror, 0u);
    EXPECT_GT(expected.unresolved, 0u);
    EXPECT_GT(expected.fetches, 0u);
    EXPECT_EQ(stats.rays.mirror, expected.mirror);
    EXPECT_EQ(stats.mirrorPixels, expected.mirror);
    EXPECT_EQ(stats.rays.hit, expected.hit);
    EXPECT_EQ(stats.rays.sky, expected.sky);
    EXPECT_EQ(stats.rays.unresolved, expected.unresolved);
    EXPECT_EQ(stats.rays.fallback, expected.fallback);
    for (int k = 1; k < kUnknownReasons; ++k)
        EXPECT_EQ(stats.rays.unknownReasons[std::size_t(k)], expected.unknownReasons[std::size_t(k)]) << unknownReasonName(UnknownReason(k));
    EXPECT_EQ(stats.rays.unknownReasons[0], 0u);
    EXPECT_EQ(stats.rays.fetches, expected.fetches);
    EXPECT_EQ(stats.rays.fetchesMax, expected.fetchesMax);
    EXPECT_TRUE(capture.countsBytes);
    EXPECT_GT(*expected.bytes, expected.fetches);  // the self test reads the BVH besides the probes
    EXPECT_EQ(stats.rays.bytes, expected.bytes);
}

INSTANTIATE_TEST_SUITE_P(Paths, RendererRayCountsGlTest, ::testing::Values("fragment", "compute"));

TEST_F(RendererUpdatesGlTest, BytesAreCountedByExactAndNotByEnvmap) {
    const Scene scene = loadScene("occluders");
    for (const char* method : {"exact", "envmap"}) {
        SCOPED_TRACE(method);
        RenderOptions options = smallOptions();
        options.method = method;
        Renderer renderer(scene, options);
        FrameStats stats;
        FrameCapture capture;
        renderer.render(&stats, &capture);
        std::uint64_t bytes = 0;
        for (std::size_t i = 0; i < capture.normal.size(); ++i)
            if (capture.normal[i].w > 0.5f) bytes += capture.info[i].z;
        ASSERT_GT(stats.rays.mirror, 0u);
        if (std::string_view(method) == "exact") {
            EXPECT_TRUE(capture.countsBytes);
            EXPECT_GT(bytes, 0u);
            EXPECT_EQ(stats.rays.bytes, bytes);
            ASSERT_TRUE(stats.rays.bytesPerRay());
            EXPECT_DOUBLE_EQ(*stats.rays.bytesPerRay(), double(bytes) / double(stats.rays.mirror));
        } else {
            // Not measured, which is not the same as nothing read.
            EXPECT_FALSE(capture.countsBytes);
            EXPECT_FALSE(stats.rays.bytes.has_value());
            EXPECT_FALSE(stats.rays.bytesPerRay().has_value());
        }
    }
}

}  // namespace
}  // namespace cubetrace
