// Probe bake: true distances, cube face orientation, mirrors left out of probes inside them, and
// the box around what the bakes drew.
#include <gtest/gtest.h>

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include <cubetrace/error.h>
#include <cubetrace/headless_context.h>

#include "passes/cube_math.h"
#include "passes/gpu_scene.h"
#include "passes/probe_hierarchy.h"
#include "passes/probes.h"
#include "scene/mesh_builder.h"
#include "testsupport/gl_fixture.h"

namespace cubetrace {
namespace {

class ProbeGlTest : public test::GlTest {};

Scene emptyRoom(glm::vec3 half) {
    Scene s;
    s.name = "empty-room";
    s.materials.push_back({.name = "wall", .baseColor = glm::vec4(0.8f)});
    for (Mesh m : makeRoom(half)) {
        m.material = 0;
        s.meshes.push_back(std::move(m));
    }
    return s;
}

/// Distance from c along unit d to the inside of the box [-half, half].
float boxDistance(glm::vec3 c, glm::vec3 d, glm::vec3 half) {
    float t = INFINITY;
    for (int i = 0; i < 3; ++i) {
        if (d[i] > 0.0f) t = std::min(t, (half[i] - c[i]) / d[i]);
        if (d[i] < 0.0f) t = std::min(t, (-half[i] - c[i]) / d[i]);
    }
    return t;
}

void checkRoom(glm::vec3 half, glm::vec3 center, int size) {
    const Scene scene = emptyRoom(half);
    GpuScene gpu(scene);
    ProbeBakePass bake{gl::ShaderSources()};
    ProbeSet probes = bake.makeTarget(scene, makeProbes(scene, {center}), size);
    bake.run(gpu, probes);
    for (int face = 0; face < 6; ++face) {
        const std::vector<float> d = ProbeBakePass::readDistance(probes, 0, face);
        float worst = 0.0f;
        for (int j = 0; j < size; ++j)
            for (int i = 0; i < size; ++i) {
                const glm::vec3 dir = glm::normalize(cubeFaceDirection(face, (i + 0.5f) / size, (j + 0.5f) / size));
                const float expected = boxDistance(center, dir, half);
                worst = std::max(worst, std::abs(d[std::size_t(j * size + i)] - expected) / expected);
            }
        // Every texel, seams and corners included: the stored value is the distance at the
        // texel centre's direction to within float rounding of the interpolated position.
        EXPECT_LT(worst, 1e-3f) << "face " << face;
    }
}

TEST_F(ProbeGlTest, CentredProbeInCubeRoomReadsHalfSizeAtFaceCentres) {
    const glm::vec3 half(2.0f);
    const int size = 64;
    const Scene scene = emptyRoom(half);
    GpuScene gpu(scene);
    ProbeBakePass bake{gl::ShaderSources()};
    ProbeSet probes = bake.makeTarget(scene, makeProbes(scene, {glm::vec3(0.0f)}), size);
    bake.run(gpu, probes);
    for (int face = 0; face < 6; ++face) {
        const std::vector<float> d = ProbeBakePass::readDistance(probes, 0, face);
        // The four texels around the face centre are half a texel off axis: 1 + 2.4e-4 at 64².
        for (int j : {size / 2 - 1, size / 2})
            for (int i : {size / 2 - 1, size / 2}) EXPECT_NEAR(d[std::size_t(j * size + i)], 2.0f, 2.0f * 1e-3f) << face;
        // Corner texels look along the diagonals, toward the room's corners at 2 * sqrt(3).
        const float s = 0.5f / size, corner = 2.0f * std::sqrt(1.0f + 2.0f * (1.0f - 2.0f * s) * (1.0f - 2.0f * s));
        EXPECT_NEAR(d[0], corner, corner * 1e-3f) << face;
        EXPECT_NEAR(d[std::size_t(size * size - 1)], corner, corner * 1e-3f) << face;
    }
    checkRoom(half, glm::vec3(0.0f), size);
}

TEST_F(ProbeGlTest, OffCentreProbeMatchesBoxDistanceInEveryDirection) {
    // An off-centre probe in a non-cubic room makes all six faces differ, so a face that is
    // rotated or flipped shows up as a distance error.
    checkRoom(glm::vec3(3.0f, 2.0f, 4.0f), glm::vec3(0.7f, -0.4f, 1.3f), 48);
}

TEST_F(ProbeGlTest, MirrorContainingTheProbeIsLeftOut) {
    Scene scene = emptyRoom(glm::vec3(3.0f));
    scene.materials.push_back({.name = "chrome", .mirror = true});
    Mesh sphere = makeUvSphere(1.0f, 32, 16);
    sphere.name = "mirror-sphere";
    sphere.material = 1;
    scene.meshes.push_back(sphere);
    const std::vector<Probe> inside = makeProbes(scene, {glm::vec3(0.0f)});
    ASSERT_EQ(inside[0].excludedMeshes, std::vector<std::size_t>{scene.meshes.size() - 1});
    const std::vector<Probe> outside = makeProbes(scene, {glm::vec3(2.0f, 0.0f, 0.0f)});
    EXPECT_TRUE(outside[0].excludedMeshes.empty());

    GpuScene gpu(scene);
    ProbeBakePass bake{gl::ShaderSources()};
    ProbeSet probes = bake.makeTarget(scene, inside, 16);
    bake.run(gpu, probes);
    // With the sphere left out, the probe sees the walls at 3 m, not the sphere at 1 m; texel
    // (8, 8) of 16² looks half a texel (1/16 in face coordinates) off the axis in s and t.
    const std::vector<float> d = ProbeBakePass::readDistance(probes, 0, 0);
    EXPECT_NEAR(d[8 * 16 + 8], 3.0f * std::sqrt(1.0f + 2.0f / 256.0f), 1e-3f);
}

TEST_F(ProbeGlTest, TheSetsContentsBoxHoldsEveryMeshItsBakesDrew) {
    // The walks end a ray that leaves ProbeSet::contents as leaving the scene, so the box must
    // hold whatever any face still stores: a bake of some faces only widens it, a full bake
    // makes it anew. Two boxes either side of the probe, each seen in one face only.
    Scene scene;
    scene.name = "two-boxes";
    scene.materials.push_back({.name = "box", .baseColor = glm::vec4(0.8f)});
    for (const float x : {-1.0f, 1.0f}) {
        Mesh box = makeBox(glm::vec3(0.25f));
        box.name = x < 0.0f ? "left" : "right";
        box.material = 0;
        box.worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(x, 0.0f, 0.0f));
        scene.meshes.push_back(box);
    }
    const std::size_t right = 1;
    GpuScene gpu(scene);
    ProbeBakePass bake{gl::ShaderSources()};
    ProbeSet probes = bake.makeTarget(scene, makeProbes(scene, {glm::vec3(0.0f)}), 16);
    EXPECT_TRUE(probes.contents.empty()) << "nothing baked yet";
    const auto is = [](const Bounds& b, glm::vec3 lo, glm::vec3 hi) {
        return glm::all(glm::lessThan(glm::abs(b.min - lo), glm::vec3(1e-4f))) && glm::all(glm::lessThan(glm::abs(b.max - hi), glm::vec3(1e-4f)));
    };
    bake.run(gpu, probes);
    EXPECT_TRUE(is(probes.contents, glm::vec3(-1.25f, -0.25f, -0.25f), glm::vec3(1.25f, 0.25f, 0.25f)));
    // The right box moves out: only the faces its old or new bounds reach (+X) are baked
    // again, and the box grows to take it in while keeping the left box, still in face -X.
    const Bounds before = gpu.meshBounds(right);
    scene.meshes[right].worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(5.0f, 0.0f, 0.0f));
    ASSERT_TRUE(gpu.updateMesh(right));
    const std::vector<std::uint32_t> stale{cubeFacesReached(before, glm::vec3(0.0f)) | cubeFacesReached(gpu.meshBounds(right), glm::vec3(0.0f))};
    ASSERT_EQ(stale[0], 1u) << "face +X alone";
    bake.run(gpu, probes, &stale);
    EXPECT_TRUE(is(probes.contents, glm::vec3(-1.25f, -0.25f, -0.25f), glm::vec3(5.25f, 0.25f, 0.25f)))
        << probes.contents.min.x << " .. " << probes.contents.max.x;
    // Back, and a full bake: the two boxes' box again.
    scene.meshes[right].worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(1.0f, 0.0f, 0.0f));
    ASSERT_TRUE(gpu.updateMesh(right));
    bake.run(gpu, probes);
    EXPECT_TRUE(is(probes.contents, glm::vec3(-1.25f, -0.25f, -0.25f), glm::vec3(1.25f, 0.25f, 0.25f)));
}

/// Bytes of one texel of level 0 as the driver stores it, from the component sizes it reports.
int storedTexelBytes(const gl::Texture& t) {
    int bits = 0;
    for (GLenum c : {GL_TEXTURE_RED_SIZE, GL_TEXTURE_GREEN_SIZE, GL_TEXTURE_BLUE_SIZE, GL_TEXTURE_ALPHA_SIZE}) {
        GLint b = 0;
        glGetTextureLevelParameteriv(t.id(), 0, c, &b);
        bits += b;
    }
    return bits / 8;
}

TEST_F(ProbeGlTest, ASetTooLargeForTheSoftwareRendererIsRefusedWithItsSize) {
    // llvmpipe addresses a texture with 32-bit byte offsets. The largest texture of a set is
    // the surface (and the radiance): 8 bytes a texel of every layer's faces, a third more than
    // the hierarchy. Two 2048² probes with 6 layers: surface 2.25 GiB, hierarchy 1.69 GiB.
    if (!isSoftwareRenderer()) GTEST_SKIP() << "the 2 GiB limit is the software renderer's";
    const Scene scene = emptyRoom(glm::vec3(2.0f));
    ProbeBakePass bake{gl::ShaderSources()};
    const std::vector<Probe> two = makeProbes(scene, {glm::vec3(0.0f), glm::vec3(0.5f)});
    try {
        ProbeSet probes = bake.makeTarget(scene, two, 2048, 6);
        ADD_FAILURE() << "a set with a 2.25 GiB surface texture was made";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Usage);
        EXPECT_NE(std::string(e.what()).find("2.25 GiB"), std::string::npos) << e.what();
    }
}

TEST_F(ProbeGlTest, EveryTextureTheWalkFetchesHasTheCountedTexelSize) {
    // Bytes per ray count kProbeTexelBytes per probe fetch, kProbeHierarchyTexelBytes per
    // hierarchy fetch: the driver's own sizes of the surface, radiance (as cube array and as the
    // 2D array view) and hierarchy must agree, as must the table the library checks its formats
    // with.
    const Scene scene = emptyRoom(glm::vec3(2.0f));
    const gl::ShaderSources shaders;
    ProbeBakePass bake(shaders);
    GpuScene gpu(scene);
    ProbeSet probes = bake.makeTarget(scene, makeProbes(scene, {glm::vec3(0.0f)}), 8, 2);
    bake.run(gpu, probes);
    ProbeHierarchyPass(shaders).run(probes);
    for (const gl::Texture* t : {&probes.surface, &probes.radiance, &probes.radianceLayers, &probes.hierarchy}) {
        const std::uint32_t counted = t == &probes.hierarchy ? kProbeHierarchyTexelBytes : kProbeTexelBytes;
        EXPECT_EQ(storedTexelBytes(*t), int(counted)) << "format " << t->desc().format;
        EXPECT_EQ(gl::texelBytes(t->desc().format), counted) << "format " << t->desc().format;
    }
    // The table itself, against the driver, for the formats it lists that are not probe ones.
    const gl::Texture rgba32ui("rgba32ui", {.format = GL_RGBA32UI}), r32f("r32f", {.format = GL_R32F});
    EXPECT_EQ(std::size_t(storedTexelBytes(rgba32ui)), gl::texelBytes(GL_RGBA32UI));
    EXPECT_EQ(std::size_t(storedTexelBytes(r32f)), gl::texelBytes(GL_R32F));
}

}  // namespace
}  // namespace cubetrace
