// Incremental scene updates (what the viewer does on every edit): a frame after meshesChanged
// or setProbes must show exactly what a renderer built from scratch on the edited scene shows,
// while baking only the probes the edit made stale. And the GPU ray counts must agree with the
// per-pixel readback they stand in for.
#include <algorithm>
#include <cstddef>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include <cubetrace/renderer.h>
#include <cubetrace/scene.h>

#include "methods/method.h"
#include "scene/builtin_scenes.h"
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

TEST_F(RendererUpdatesGlTest, StillSceneBakesOnceThenReusesTheProbes) {
    const Scene scene = loadScene("torus");
    Renderer renderer(scene, smallOptions());
    FrameStats first, second;
    const Image a = renderer.render(&first);
    const Image b = renderer.render(&second);
    EXPECT_EQ(first.probesBaked, 1u);
    EXPECT_EQ(second.probesBaked, 0u);
    const auto hasPass = [](const FrameStats& s, std::string_view name) {
        return std::any_of(s.timeMs.begin(), s.timeMs.end(), [&](const auto& t) { return t.first == name; });
    };
    EXPECT_TRUE(hasPass(first, "bake"));
    EXPECT_FALSE(hasPass(second, "bake"));
    EXPECT_EQ(a.rgba, b.rgba);
    renderer.invalidateProbes();
    FrameStats third;
    renderer.render(&third);
    EXPECT_EQ(third.probesBaked, 1u);
}

TEST_F(RendererUpdatesGlTest, MovingAnObjectRebakesAndMatchesAFreshRenderer) {
    Scene scene = builtin::makeOrbitScene(0.0f);
    Renderer renderer(scene, smallOptions());
    renderer.render();
    builtin::setOrbitTime(scene, 1.7f);
    renderer.meshesChanged({meshIndex(scene, builtin::kOrbitMovingName)});
    FrameStats stats;
    const Image moved = renderer.render(&stats);
    EXPECT_EQ(stats.probesBaked, 1u);  // the probe sees the orbiter
    EXPECT_EQ(moved.rgba, freshRender(scene, smallOptions()).rgba);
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

TEST_F(RendererUpdatesGlTest, GpuRayCountsMatchThePerPixelReadback) {
    const Scene scene = loadScene("occluders");
    RenderOptions options = smallOptions();
    options.unresolved = "flag";  // leave some rays unresolved
    Renderer renderer(scene, options);
    FrameStats stats;
    FrameCapture capture;
    renderer.render(&stats, &capture);
    RayCounts expected;
    for (std::size_t i = 0; i < capture.normal.size(); ++i) {
        if (capture.normal[i].w <= 0.5f) continue;
        ++expected.mirror;
        const RayInfo info = unpackRayInfo(capture.info[i].y);
        expected.hit += info.status == RayStatus::Hit;
        expected.sky += info.status == RayStatus::Sky;
        expected.unresolved += info.status == RayStatus::Unresolved;
        expected.fallback += info.fallback;
        expected.fetches += capture.info[i].x;
        expected.fetchesMax = std::max<std::uint64_t>(expected.fetchesMax, capture.info[i].x);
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
    EXPECT_EQ(stats.rays.fetches, expected.fetches);
    EXPECT_EQ(stats.rays.fetchesMax, expected.fetchesMax);
}

}  // namespace
}  // namespace cubetrace
