// compareWithReference end to end: the metrics catch a wrong method, and degenerate frames
// (no mirror pixels) give finite figures.
#include <gtest/gtest.h>

#include <cmath>

#include <cubetrace/compare.h>
#include <cubetrace/renderer.h>

#include "scene/mesh_builder.h"
#include "testsupport/gl_fixture.h"

namespace cubetrace {
namespace {

class CompareGlTest : public test::GlTest {};

TEST_F(CompareGlTest, EnvmapScoresFarBelowExactOnSphereRoom) {
    // envmap treats the room as infinitely far; with the probe at the sphere's centre almost no
    // reflected ray meets the point the probe saw in its direction within 1 % of the ray length.
    const Scene scene = loadScene("sphere-room");
    const CompareResult r = compareWithReference(scene, {.width = 64, .height = 64, .probeSize = 64, .method = "envmap"});
    EXPECT_GT(r.mirrorPixels, 64u * 64u / 10u);
    EXPECT_LT(r.hitAccuracy, 0.9);
    EXPECT_GT(r.falseHits, 0.1);
    EXPECT_EQ(r.unresolved, 0.0);
    EXPECT_LT(r.psnrDb, 40.0);
    EXPECT_LT(r.ssim, 1.0);
    EXPECT_EQ(r.image.width, 64);
    EXPECT_EQ(r.reference.rgba.size(), r.image.rgba.size());
    EXPECT_EQ(r.error.rgba.size(), r.image.rgba.size());
    EXPECT_GT(r.referenceRaysPerSecond, 0.0);
    EXPECT_FALSE(r.fetchesMean.has_value());  // envmap counts no fetches
    EXPECT_FALSE(r.bytesPerRay.has_value());  // nor bytes
}

TEST_F(CompareGlTest, BytesPerRayIsTheMeanOverTheComparedRays) {
    // compare's mean over the reference's rays and the GPU ray counts' sum over the mirror
    // pixels describe the same rays: the same figure.
    const Scene scene = loadScene("sphere-room");
    for (const char* method : {"exact", "cubetrace"}) {
        const CompareResult r = compareWithReference(scene, {.width = 32, .height = 32, .probeSize = 32, .method = method});
        ASSERT_TRUE(r.bytesPerRay.has_value()) << method;
        ASSERT_TRUE(r.stats.rays.bytes.has_value()) << method;
        EXPECT_GT(*r.bytesPerRay, 0.0) << method;
        EXPECT_EQ(r.mirrorPixels, r.stats.rays.mirror) << method;
        EXPECT_DOUBLE_EQ(*r.bytesPerRay, *r.stats.rays.bytesPerRay()) << method;
    }
}

TEST_F(CompareGlTest, ARayThroughAnotherNumberOfMirrorsIsNotAccurate) {
    // The same end point or sky reached through another number of mirrors is another path:
    // compareFrame reads each ray's bounces from the method (info bits 12-15). It read none, and
    // envmap's sky rays that the reference saw leave after two bounces of the torus counted.
    const Scene scene = loadScene("torus");
    const RenderOptions options{.width = 48, .height = 48, .probeSize = 32, .method = "exact"};
    Renderer renderer(scene, options);
    FrameStats stats;
    FrameCapture capture;
    Image image = renderer.render(&stats, &capture);
    const CompareResult right = compareFrame(scene, image, stats, capture);
    EXPECT_GT(right.hitAccuracy, 0.999);
    for (glm::uvec4& info : capture.info) info.y += 1u << 12;  // one more bounce on every ray
    const CompareResult wrong = compareFrame(scene, image, stats, capture, {.reference = &right.referenceFrame});
    EXPECT_EQ(wrong.hitAccuracy, 0.0);
}

TEST_F(CompareGlTest, SceneWithoutMirrorsGivesZeroPixelsAndFiniteFigures) {
    Scene scene;
    scene.name = "no-mirrors";
    scene.materials.push_back({.name = "wall"});
    for (Mesh m : makeRoom(glm::vec3(3.0f))) scene.meshes.push_back(std::move(m));
    scene.camera = {.position = {0, 0, 2}, .target = {0, 0, 0}};
    const CompareResult r = compareWithReference(scene, {.width = 32, .height = 32, .probeSize = 16});
    EXPECT_EQ(r.mirrorPixels, 0u);
    EXPECT_EQ(r.stats.mirrorPixels, 0u);
    for (double v : {r.hitAccuracy, r.falseHits, r.unresolved, r.mae, r.ssim}) EXPECT_TRUE(std::isfinite(v));
}

}  // namespace
}  // namespace cubetrace
