// The self-test bound (src/methods/self_test_bound.h): which mirrors it covers, and that
// skipping the exact self-test where it applies changes no answer while it cuts the bytes a
// ray reads.
#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include <cubetrace/renderer.h>
#include <cubetrace/scene.h>

#include "methods/method.h"
#include "methods/self_test_bound.h"
#include "scene/builtin_scenes.h"
#include "scene/mesh_builder.h"
#include "testsupport/gl_fixture.h"

namespace cubetrace {
namespace {

Scene oneMesh(Mesh mesh) {
    Scene s = loadScene("sphere-room");
    s.meshes = {std::move(mesh)};
    return s;
}

TEST(SelfTestBound, CoversConvexAndFlatMirrorsOnly) {
    const SelfTestBound sphere = selfTestBound(oneMesh(makeUvSphere(1.0f, 32, 16)), {0});
    EXPECT_EQ(sphere.kind, SelfTestBound::Kind::Convex);
    // Smooth normals of a 32 x 16 sphere lie within a few degrees of their faces' normals.
    EXPECT_GT(sphere.margin, 0.0f);
    EXPECT_LT(sphere.margin, 0.3f);
    EXPECT_EQ(selfTestBound(oneMesh(makeQuad(2.0f, 1.0f)), {0}).kind, SelfTestBound::Kind::Flat);
    EXPECT_EQ(selfTestBound(oneMesh(makeTorus(1.2f, 0.45f, 24, 12)), {0}).kind, SelfTestBound::Kind::None);
    // Turned inside out (normals inward): the mesh lies in front of its faces, a ray leaving
    // it inward meets it again.
    Mesh inward = makeUvSphere(1.0f, 32, 16);
    for (glm::vec3& n : inward.normals) n = -n;
    EXPECT_EQ(selfTestBound(oneMesh(inward), {0}).kind, SelfTestBound::Kind::None);
    // Moved and stretched: still convex (from the last bound, without the exhaustive test),
    // with the margin of the new normals.
    Scene moved = oneMesh(makeUvSphere(1.0f, 32, 16));
    moved.meshes[0].worldFromObject = glm::scale(glm::translate(glm::mat4(1.0f), glm::vec3(1, 2, 3)), glm::vec3(3.0f, 1.0f, 1.0f));
    const SelfTestBound again = selfTestBound(moved, {0}, &sphere);
    EXPECT_EQ(again.kind, SelfTestBound::Kind::Convex);
    EXPECT_EQ(again.margin, selfTestBound(moved, {0}).margin);
    EXPECT_NE(again.margin, sphere.margin);
    // A concave mirror moved stays without a bound, from the last one's kind as well.
    Scene torus = oneMesh(makeTorus(1.2f, 0.45f, 24, 12));
    const SelfTestBound concave = selfTestBound(torus, {0});
    torus.meshes[0].worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(0, 1, 0));
    EXPECT_EQ(selfTestBound(torus, {0}, &concave).kind, SelfTestBound::Kind::None);
    // Two mirrors: one may reflect in the other.
    Scene two = oneMesh(makeUvSphere(1.0f, 32, 16));
    two.meshes.push_back(makeQuad(2.0f, 1.0f));
    EXPECT_EQ(selfTestBound(two, {0, 1}).kind, SelfTestBound::Kind::None);
    EXPECT_EQ(selfTestBound(two, {}).kind, SelfTestBound::Kind::None);
}

class SelfTestBoundGlTest : public test::GlTest, public ::testing::WithParamInterface<std::string> {};

FrameCapture capture(const Scene& scene, RenderOptions o) {
    FrameCapture c;
    Renderer r(scene, o);
    r.render(nullptr, &c);
    return c;
}

// Same colour, hit, status and fetches per pixel with and without the bound; returns the mean
// bytes per mirror ray of both.
std::pair<double, double> compareWithAndWithout(const Scene& scene, RenderOptions o) {
    const FrameCapture with = capture(scene, o);
    o.selfTestBound = false;
    const FrameCapture without = capture(scene, o);
    std::size_t rays = 0;
    double bytesWith = 0.0, bytesWithout = 0.0;
    for (std::size_t i = 0; i < with.normal.size(); ++i) {
        if (with.normal[i].w < 0.5f) continue;
        ++rays;
        EXPECT_EQ(with.reflection[i], without.reflection[i]) << i;
        EXPECT_EQ(with.hit[i], without.hit[i]) << i;
        EXPECT_EQ(with.info[i].x, without.info[i].x) << i;
        EXPECT_EQ(with.info[i].y, without.info[i].y) << i;
        bytesWith += with.info[i].z;
        bytesWithout += without.info[i].z;
    }
    EXPECT_GT(rays, 100u);
    return {bytesWith / double(rays), bytesWithout / double(rays)};
}

TEST_P(SelfTestBoundGlTest, SkippingTheSelfTestChangesNoAnswer) {
    const Scene scene = loadScene(GetParam());
    const auto [with, without] =
        compareWithAndWithout(scene, {.width = 64, .height = 64, .probeSize = 64, .method = "cubetrace", .unresolved = "flag"});
    const std::vector<std::size_t> mirrors = [&] {
        std::vector<std::size_t> m;
        for (std::size_t i = 0; i < scene.meshes.size(); ++i)
            if (scene.isMirror(scene.meshes[i])) m.push_back(i);
        return m;
    }();
    const SelfTestBound bound = selfTestBound(scene, mirrors);
    if (bound.kind == SelfTestBound::Kind::None) {
        EXPECT_EQ(with, without);
    } else {
        EXPECT_LT(with, without);
        // On a finely tessellated mirror most of a ray's bytes were the self-test's walk into
        // the mirrors' BVH (planar's two-triangle mirror cost one node).
        if (scene.meshes[bound.mesh].triangleCount() > 1000) {
            EXPECT_LT(with, 0.5 * without) << with << " against " << without;
        }
    }
}

INSTANTIATE_TEST_SUITE_P(BuiltinScenes, SelfTestBoundGlTest, ::testing::Values("sphere-room", "torus", "occluders", "planar"),
                         [](const auto& info) {
                             std::string name = info.param;
                             for (char& ch : name)
                                 if (ch == '-') ch = '_';
                             return name;
                         });

TEST_F(SelfTestBoundGlTest, FromInsideAConvexMirrorNothingIsSkipped) {
    // The camera inside the mirror sphere sees its inside: the normals turned toward the eye,
    // the rays go back into the sphere and meet it again. The bound must not apply.
    Scene scene = loadScene("sphere-room");
    scene.camera.position = builtin::kSphereRoomSphereCenter + glm::vec3(0.2f, 0.1f, 0.3f);
    scene.camera.target = builtin::kSphereRoomSphereCenter + glm::vec3(0.0f, 0.0f, -1.0f);
    const auto [with, without] =
        compareWithAndWithout(scene, {.width = 48, .height = 48, .probeSize = 32, .method = "cubetrace", .unresolved = "flag"});
    EXPECT_EQ(with, without);
}

}  // namespace
}  // namespace cubetrace
