// Method `parallax`: exact where the scene is its proxy box, and every output written.
#include <gtest/gtest.h>

#include <cubetrace/compare.h>

#include "methods/parallax.h"
#include "scene/mesh_builder.h"
#include "testsupport/gl_fixture.h"

namespace cubetrace {
namespace {

class ParallaxGlTest : public test::GlTest {};

// A mirror sphere off the centre of an empty box room: the room's bounds are the proxy box,
// so every reflected ray's box exit is the wall point it really hits.
Scene boxRoomWithSphere() {
    Scene s;
    s.name = "parallax-room";
    const glm::vec3 colors[kRoomWallCount] = {{0.7f, 0.1f, 0.1f}, {0.1f, 0.2f, 0.7f}, {0.1f, 0.6f, 0.2f},
                                              {0.7f, 0.6f, 0.1f}, {0.5f, 0.5f, 0.5f}, {0.9f, 0.9f, 0.9f}};
    std::array<Mesh, kRoomWallCount> walls = makeRoom({3.0f, 2.0f, 4.0f});
    for (int i = 0; i < kRoomWallCount; ++i) {
        s.materials.push_back({.name = walls[std::size_t(i)].name, .baseColor = glm::vec4(colors[i], 1.0f)});
        walls[std::size_t(i)].material = i;
        s.meshes.push_back(std::move(walls[std::size_t(i)]));
    }
    s.materials.push_back({.name = "chrome", .mirror = true});
    Mesh sphere = makeUvSphere(0.6f, 96, 48);
    sphere.name = "mirror";
    sphere.material = kRoomWallCount;
    const glm::vec3 center{0.4f, -0.3f, -0.5f};
    sphere.worldFromObject = makeTransform({.translation = center});
    s.meshes.push_back(std::move(sphere));
    s.probes = {center};
    s.camera = {.position = {-1.0f, 0.5f, 3.0f}, .target = center, .fovYDegrees = 40.0f};
    return s;
}

TEST_F(ParallaxGlTest, ExactWhereTheSceneIsTheProxyBox) {
    const Scene scene = boxRoomWithSphere();
    const RenderOptions base{.width = 64, .height = 64, .probeSize = 256};
    RenderOptions parallax = base, envmap = base;
    parallax.method = "parallax";
    envmap.method = "envmap";
    const CompareResult p = compareWithReference(scene, parallax);
    const CompareResult e = compareWithReference(scene, envmap, {.reference = &p.referenceFrame});
    ASSERT_GT(p.mirrorPixels, 500u);
    EXPECT_TRUE(e.referenceReused);
    // What is left is the probe's nearest-texel distance: the lookup direction is at most half a
    // texel (0.18 degrees at 256^2, 3e-3 rad) off the stored one, which moves the hit by about
    // d tan(theta) * 3e-3 for a wall seen at angle theta from the probe, d its distance: beyond
    // 1 % of the ray length only for walls seen at more than ~70 degrees, a sliver of the rays.
    // (Measured: 100 %.) envmap, blind to parallax, gets almost nothing right in the same room.
    EXPECT_GE(p.hitAccuracy, 0.95);
    EXPECT_NEAR(p.falseHits, 1.0 - p.hitAccuracy, 1e-12);  // every ray hits a wall: a miss is a false hit
    EXPECT_LT(e.hitAccuracy, 0.2);
}

TEST_F(ParallaxGlTest, WritesEveryOutputOfEveryMirrorPixel) {
    for (const char* name : {"sphere-room", "torus"}) {
        const Scene scene = loadScene(name);
        Renderer renderer(scene, {.width = 48, .height = 48, .probeSize = 32, .method = "parallax"});
        FrameCapture c;
        renderer.render(nullptr, &c);
        std::size_t mirror = 0;
        for (std::size_t i = 0; i < c.normal.size(); ++i) {
            if (c.normal[i].w < 0.5f) continue;
            ++mirror;
            const int status = int(c.hit[i].w + 0.5f);
            EXPECT_TRUE(status == int(RayStatus::Hit) || status == int(RayStatus::Sky)) << name << " pixel " << i;
            EXPECT_EQ(int(c.info[i].y & 0xFu), status) << name << " pixel " << i;
            EXPECT_EQ(int((c.info[i].y >> 4) & 0xFFu), 1) << name << ": probe 0 answered";
            EXPECT_EQ(c.reflection[i].w, 1.0f) << name << " pixel " << i;
        }
        EXPECT_GT(mirror, 50u) << name;
    }
}

}  // namespace
}  // namespace cubetrace
