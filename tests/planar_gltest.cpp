// Method `planar`: the plane fit, its refusals, and its accuracy on the `planar` scene.
#include <gtest/gtest.h>

#include <cubetrace/compare.h>
#include <cubetrace/error.h>

#include "methods/planar.h"
#include "scene/builtin_scenes.h"
#include "scene/mesh_builder.h"
#include "testsupport/gl_fixture.h"

namespace cubetrace {
namespace {

class PlanarGlTest : public test::GlTest {};

TEST(PlanarPlaneTest, FitsThePlanarScenesMirror) {
    const Scene scene = loadScene("planar");
    const std::optional<MirrorPlane> plane = fitMirrorPlane(scene);
    ASSERT_TRUE(plane.has_value());
    EXPECT_EQ(scene.meshes[plane->mesh].name, builtin::kPlanarMirrorName);
    const glm::dvec3 n(builtin::kPlanarMirrorNormal);
    // The fitted normal may point either way; the plane passes through the mirror's centre.
    EXPECT_NEAR(std::abs(glm::dot(plane->normal, n)), 1.0, 1e-9);
    EXPECT_NEAR(glm::dot(plane->normal, glm::dvec3(builtin::kPlanarMirrorCenter)) + plane->offset, 0.0, 1e-6);
    EXPECT_LT(plane->maxDeviation, 1e-6);
}

TEST(PlanarPlaneTest, RefusesCurvedMirrorsAndTwoMirrors) {
    for (const char* name : {"sphere-room", "torus", "panel"}) {
        try {
            fitMirrorPlane(loadScene(name));
            ADD_FAILURE() << name << ": a curved mirror was accepted";
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::Usage) << name;
            EXPECT_NE(std::string(e.what()).find("planar needs a planar mirror"), std::string::npos) << e.what();
        }
    }
    Scene two = loadScene("planar");
    Mesh copy = two.meshes[fitMirrorPlane(two)->mesh];
    copy.name = "second-mirror";
    copy.worldFromObject = makeTransform({.translation = {3.0f, 1.0f, 0.0f}}) * copy.worldFromObject;
    two.meshes.push_back(copy);
    try {
        fitMirrorPlane(two);
        ADD_FAILURE() << "two mirrors were accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Usage);
        EXPECT_NE(std::string(e.what()).find("second-mirror"), std::string::npos) << e.what();
    }
    // No mirror: nothing to fit, nothing to refuse.
    Scene none = loadScene("planar");
    none.materials[std::size_t(none.meshes[fitMirrorPlane(none)->mesh].material)].mirror = false;
    EXPECT_FALSE(fitMirrorPlane(none).has_value());
}

TEST_F(PlanarGlTest, MatchesTheReferenceOnThePlanarScene) {
    // Pass 1 rasterizes the reflected scene at the G-buffer's own pixel centres, so it samples
    // exactly the rays the reference traces; they can disagree only where a pixel centre
    // grazes a silhouette edge within float rounding. 1 % of 64 x 64 mirror rays leaves room
    // for a handful of such edge pixels, no more.
    const Scene scene = loadScene("planar");
    const CompareResult r = compareWithReference(scene, {.width = 64, .height = 64, .probeSize = 16, .method = "planar"});
    ASSERT_GT(r.mirrorPixels, 300u);
    EXPECT_GE(r.hitAccuracy, 0.99);
    EXPECT_LE(r.falseHits, 0.01);
    EXPECT_EQ(r.unresolved, 0.0);
    EXPECT_EQ(r.stats.probeSize, 0);  // planar bakes no probes
    EXPECT_FALSE(r.fetchesMean.has_value());
    // Larger frames have proportionally fewer edge pixels.
    const CompareResult big = compareWithReference(scene, {.width = 160, .height = 160, .probeSize = 16, .method = "planar"});
    EXPECT_GE(big.hitAccuracy, 0.995);
}

TEST_F(PlanarGlTest, WritesEveryOutputOfEveryMirrorPixel) {
    const Scene scene = loadScene("planar");
    Renderer renderer(scene, {.width = 48, .height = 48, .probeSize = 16, .method = "planar"});
    FrameCapture c;
    renderer.render(nullptr, &c);
    std::size_t mirror = 0;
    for (std::size_t i = 0; i < c.normal.size(); ++i) {
        if (c.normal[i].w < 0.5f) continue;
        ++mirror;
        const int status = int(c.hit[i].w + 0.5f);
        EXPECT_TRUE(status == int(RayStatus::Hit) || status == int(RayStatus::Sky)) << "pixel " << i;
        EXPECT_EQ(int(c.info[i].y & 0xFu), status) << "pixel " << i;
        EXPECT_EQ(c.reflection[i].w, 1.0f) << "pixel " << i;
    }
    EXPECT_GT(mirror, 100u);
}

TEST_F(PlanarGlTest, RendererRefusesACurvedMirrorWithAUsageError) {
    const Scene scene = loadScene("sphere-room");
    try {
        Renderer renderer(scene, {.width = 16, .height = 16, .probeSize = 16, .method = "planar"});
        ADD_FAILURE() << "planar accepted the sphere";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Usage);
        EXPECT_NE(std::string(e.what()).find("planar needs a planar mirror"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace cubetrace
