// Method `exact`: the BVH Embree builds and we flatten (CPU checks of its structure), and the
// GPU traversal against two independent CPU answers for the same G-buffer rays: a brute-force
// double-precision ray-triangle loop (one reflection) and the Embree reference tracer (three).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <cubetrace/error.h>
#include <cubetrace/scene.h>

#include "methods/bvh.h"
#include "methods/exact.h"
#include "passes/gbuffer.h"
#include "passes/gpu_scene.h"
#include "reference/embree_tracer.h"
#include "reference/rays.h"
#include "scene/builtin_scenes.h"
#include "testsupport/gl_fixture.h"

namespace cubetrace {
namespace {

// ---- the BVH, on the CPU ------------------------------------------------------------------

bool boxContains(const BvhNode& outer, glm::vec3 lo, glm::vec3 hi) {
    return glm::all(glm::lessThanEqual(outer.boundsMin, lo)) && glm::all(glm::greaterThanEqual(outer.boundsMax, hi));
}

/// Walks the flat BVH from the root and checks every invariant the GLSL traversal relies on.
void checkBvh(const BvhBuildInput& input, const FlatBvh& bvh, int maxLeafSize) {
    const std::size_t n = input.triangles.size();
    if (n == 0) {
        EXPECT_TRUE(bvh.nodes.empty());
        EXPECT_TRUE(bvh.triangleOrder.empty());
        return;
    }
    ASSERT_FALSE(bvh.nodes.empty());
    ASSERT_EQ(bvh.triangleOrder.size(), n);
    EXPECT_LE(bvh.depth, kBvhMaxDepth);
    std::vector<int> nodeVisits(bvh.nodes.size(), 0), triangleSeen(n, 0);
    struct Item {
        std::int32_t node;
        int depth;
    };
    std::vector<Item> stack{{0, 0}};
    int deepest = 0, leaves = 0;
    while (!stack.empty()) {
        const Item it = stack.back();
        stack.pop_back();
        ASSERT_GE(it.node, 0);
        ASSERT_LT(std::size_t(it.node), bvh.nodes.size());
        ++nodeVisits[std::size_t(it.node)];
        deepest = std::max(deepest, it.depth);
        const BvhNode& node = bvh.nodes[std::size_t(it.node)];
        if (node.count > 0) {
            ++leaves;
            EXPECT_LE(node.count, maxLeafSize);
            ASSERT_GE(node.first, 0);
            ASSERT_LE(std::size_t(node.first) + std::size_t(node.count), n);
            for (std::int32_t i = node.first; i < node.first + node.count; ++i) {
                const std::uint32_t tri = bvh.triangleOrder[std::size_t(i)];
                ASSERT_LT(tri, n);
                ++triangleSeen[tri];
                const BvhInputTriangle& t = input.triangles[tri];
                EXPECT_TRUE(boxContains(node, glm::min(t.v0, glm::min(t.v1, t.v2)), glm::max(t.v0, glm::max(t.v1, t.v2))))
                    << "triangle " << tri << " outside leaf " << it.node;
            }
            continue;
        }
        ASSERT_EQ(node.count, 0) << "node " << it.node;
        // Depth-first: the first child follows its parent, the second comes after that subtree.
        const std::int32_t children[2] = {it.node + 1, node.first};
        EXPECT_GT(node.first, it.node + 1) << "node " << it.node;
        for (const std::int32_t c : children) {
            ASSERT_LT(std::size_t(c), bvh.nodes.size());
            const BvhNode& child = bvh.nodes[std::size_t(c)];
            EXPECT_TRUE(boxContains(node, child.boundsMin, child.boundsMax)) << "child " << c << " of " << it.node;
            stack.push_back({c, it.depth + 1});
        }
    }
    EXPECT_EQ(deepest, bvh.depth);
    EXPECT_EQ(leaves, bvh.leafCount);
    for (std::size_t i = 0; i < nodeVisits.size(); ++i) EXPECT_EQ(nodeVisits[i], 1) << "node " << i;
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(triangleSeen[i], 1) << "triangle " << i;
    // The root box is exactly the bounds of all triangles.
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (const BvhInputTriangle& t : input.triangles) {
        lo = glm::min(lo, glm::min(t.v0, glm::min(t.v1, t.v2)));
        hi = glm::max(hi, glm::max(t.v0, glm::max(t.v1, t.v2)));
    }
    EXPECT_EQ(bvh.nodes[0].boundsMin, lo);
    EXPECT_EQ(bvh.nodes[0].boundsMax, hi);
}

BvhBuildInput randomTriangles(std::size_t count, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> pos(-10.0f, 10.0f), size(0.0f, 0.5f);
    BvhBuildInput in;
    for (std::size_t i = 0; i < count; ++i) {
        const glm::vec3 c(pos(rng), pos(rng), pos(rng));
        const float s = size(rng);
        in.triangles.push_back({c, c + glm::vec3(s, 0.1f * s, 0.0f), c + glm::vec3(0.0f, s, 0.3f * s), 0u, std::uint32_t(i)});
    }
    return in;
}

TEST(ExactBvhTest, RandomTrianglesLieInExactlyOneLeafInsideEveryBoxAbove) {
    const BvhBuildInput in = randomTriangles(5000, 7);
    const FlatBvh bvh = buildBvh(in);
    checkBvh(in, bvh, 4);
    EXPECT_GT(bvh.leafCount, 5000 / 4 - 1);
    EXPECT_LT(bvh.depth, 40) << "SAH on uniform random triangles should be near log2(5000 / 4) ~ 10 deep";
}

TEST(ExactBvhTest, EmptySingleAndFewTriangles) {
    const BvhBuildInput all = randomTriangles(3, 1);
    for (std::size_t n : {0u, 1u, 2u, 3u}) {
        BvhBuildInput in;
        in.triangles.assign(all.triangles.begin(), all.triangles.begin() + std::ptrdiff_t(n));
        const FlatBvh bvh = buildBvh(in);
        checkBvh(in, bvh, 4);
        if (n == 1) {
            // The root itself is the one leaf.
            ASSERT_EQ(bvh.nodes.size(), 1u);
            EXPECT_EQ(bvh.nodes[0].count, 1);
            EXPECT_EQ(bvh.depth, 0);
        }
    }
}

TEST(ExactBvhTest, CoincidentTrianglesStillSplitIntoSmallLeaves) {
    // No SAH split separates identical boxes: Embree's large-leaf fallback must still respect
    // the leaf size, and every copy must stay in the tree.
    BvhBuildInput in;
    for (std::uint32_t i = 0; i < 1000; ++i) in.triangles.push_back({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0u, i});
    const FlatBvh bvh = buildBvh(in, {.maxLeafSize = 2});
    checkBvh(in, bvh, 2);
}

TEST(ExactBvhTest, SceneAndMeshSubsetKeepTheirIds) {
    const Scene scene = loadScene("sphere-room");
    const BvhBuildInput all = gatherTriangles(scene);
    ASSERT_EQ(all.triangles.size(), scene.triangleCount());
    checkBvh(all, buildBvh(all), 4);

    std::size_t mirror = 0;
    while (scene.meshes[mirror].name != builtin::kSphereRoomMirrorName) ++mirror;
    const std::size_t subset[1] = {mirror};
    const BvhBuildInput own = gatherTriangles(scene, subset);
    ASSERT_EQ(own.triangles.size(), scene.meshes[mirror].triangleCount());
    for (std::size_t i = 0; i < own.triangles.size(); ++i) {
        EXPECT_EQ(own.triangles[i].mesh, mirror);
        EXPECT_EQ(own.triangles[i].prim, i);
    }
    checkBvh(own, buildBvh(own), 4);
    const std::size_t bad[1] = {scene.meshes.size()};
    EXPECT_THROW(gatherTriangles(scene, bad), Error);
}

// ---- the GPU method -----------------------------------------------------------------------

class ExactGlTest : public test::GlTest {};

/// One frame's G-buffer and the exact method's per-pixel answers.
struct ExactFrame {
    GBufferData gbuffer;
    std::vector<ReflectionRay> rays;
    std::vector<glm::vec4> hit, color;  // GL row order, like the G-buffer
};

ExactFrame renderExact(const Scene& scene, int w, int h, ExactMethod& method) {
    GpuScene gpu(scene);
    gpu.uploadCamera(makeCameraUniforms(scene.camera, scene.worldBounds(), w, h));
    const gl::ShaderSources shaders;
    GBufferPass pass{shaders};
    GBuffer g = pass.makeTarget(w, h);
    pass.run(gpu, g);
    ReflectionTarget target = makeReflectionTarget(w, h);
    const float zero[4] = {0, 0, 0, 0};
    glClearNamedFramebufferfv(target.framebuffer.id(), GL_COLOR, 0, zero);
    glClearNamedFramebufferfv(target.framebuffer.id(), GL_COLOR, 1, zero);
    method.trace({gpu, g, nullptr}, target);

    ExactFrame f;
    f.gbuffer = GBufferPass::read(g);
    f.rays = reflectionRays(f.gbuffer, scene.camera.position);
    const std::size_t n = std::size_t(w) * std::size_t(h);
    f.hit.resize(n);
    f.color.resize(n);
    glGetTextureImage(target.hit.id(), 0, GL_RGBA, GL_FLOAT, GLsizei(n * sizeof(glm::vec4)), f.hit.data());
    glGetTextureImage(target.color.id(), 0, GL_RGBA, GL_FLOAT, GLsizei(n * sizeof(glm::vec4)), f.color.data());
    return f;
}

/// Closest hit by testing every triangle, Moeller-Trumbore in double precision: independent of
/// both Embree and the GLSL code. False for none.
bool bruteForceHit(const std::vector<BvhInputTriangle>& tris, glm::dvec3 o, glm::dvec3 d, glm::dvec3& p) {
    double best = INFINITY;
    for (const BvhInputTriangle& t : tris) {
        const glm::dvec3 v0(t.v0), e1 = glm::dvec3(t.v1) - v0, e2 = glm::dvec3(t.v2) - v0;
        const glm::dvec3 q = glm::cross(d, e2);
        const double det = glm::dot(e1, q);
        if (det == 0.0) continue;
        const glm::dvec3 s = o - v0;
        const double u = glm::dot(s, q) / det;
        if (u < 0.0 || u > 1.0) continue;
        const glm::dvec3 r = glm::cross(s, e1);
        const double v = glm::dot(d, r) / det;
        if (v < 0.0 || u + v > 1.0) continue;
        const double tt = glm::dot(e2, r) / det;
        if (tt > 0.0 && tt < best) best = tt;
    }
    if (!std::isfinite(best)) return false;
    p = o + best * d;
    return true;
}

constexpr int kSize = 48;

// Status or hit point may differ only on rays that graze an edge or a silhouette, where the
// GPU's and the CPU's float rounding of the same ray pick different sides: at 48 x 48 a few
// per mille of the rays at most. 1e-3 of the ray length is far above float rounding of a hit
// (about 1e-6) and far below any feature of the scenes.
constexpr double kAgreeShare = 0.999;
constexpr double kHitTolerance = 1e-3;

TEST_F(ExactGlTest, OneReflectionMatchesBruteForceOnEveryBuiltinScene) {
    ExactMethod method{gl::ShaderSources(), {.bounces = 1}};
    for (const BuiltinSceneInfo& info : builtinScenes()) {
        const Scene scene = loadScene(info.name);
        if (scene.triangleCount() > 200'000) continue;  // `dense`: the Embree comparison below covers it
        SCOPED_TRACE(std::string(info.name));
        method.prepare(scene);
        const ExactFrame f = renderExact(scene, kSize, kSize, method);
        const std::vector<BvhInputTriangle> tris = gatherTriangles(scene).triangles;
        ASSERT_FALSE(f.rays.empty());
        std::size_t agree = 0;
        for (const ReflectionRay& ray : f.rays) {
            const glm::vec4 gpu = f.hit[ray.pixel];
            glm::dvec3 p;
            const bool hit = bruteForceHit(tris, glm::dvec3(ray.origin), glm::dvec3(ray.direction), p);
            if (!hit) {
                agree += gpu.w == float(RayStatus::Sky);
                continue;
            }
            const double err = glm::length(glm::dvec3(glm::vec3(gpu)) - p) / glm::length(p - glm::dvec3(ray.origin));
            agree += gpu.w == float(RayStatus::Hit) && err < kHitTolerance;
        }
        EXPECT_GE(double(agree), kAgreeShare * double(f.rays.size())) << agree << " of " << f.rays.size() << " rays agree";
        // Pixels that are not mirrors keep the cleared value.
        for (std::size_t i = 0; i < f.hit.size(); ++i) {
            if (f.gbuffer.normal[i].w < 0.5f) {
                ASSERT_EQ(f.hit[i].w, float(RayStatus::None)) << "pixel " << i;
            }
        }
    }
}

TEST_F(ExactGlTest, ThreeBouncesMatchTheEmbreeReferenceOnEveryBuiltinScene) {
    ExactMethod method{gl::ShaderSources()};  // default: 3 bounces, as the reference
    ASSERT_EQ(method.bounces(), 3);
    for (const BuiltinSceneInfo& info : builtinScenes()) {
        const Scene scene = loadScene(info.name);
        SCOPED_TRACE(std::string(info.name));
        const ExactFrame f = renderExact(scene, kSize, kSize, method);  // trace() prepares the scene itself
        ASSERT_NE(method.bvh(), nullptr);
        EXPECT_EQ(method.bvh()->triangleCount(), scene.triangleCount());
        const ReferenceTracer reference(scene);
        const std::vector<ReferenceHit> ref = reference.trace(f.rays, {.maxBounces = 3});
        std::size_t agree = 0, colorAgree = 0, hits = 0;
        for (std::size_t i = 0; i < f.rays.size(); ++i) {
            const glm::vec4 gpu = f.hit[f.rays[i].pixel];
            const ReferenceHit& r = ref[i];
            bool same = gpu.w == float(r.status);
            if (same && r.status == TraceStatus::Hit) {
                ++hits;
                // Relative to the final segment, whose length the error of its hit scales with.
                same = glm::length(glm::vec3(gpu) - r.position) < kHitTolerance * glm::length(r.position - r.origin);
            }
            agree += same;
            // Radiance: RGBA16F keeps 11 bits (5e-4 relative); the texture filter and shading
            // are the reference's arithmetic in float. 2e-3 covers both with room.
            const glm::vec3 c(f.color[f.rays[i].pixel]);
            colorAgree += glm::all(glm::lessThan(glm::abs(c - r.radiance), glm::vec3(2e-3f) + 1e-3f * r.radiance));
        }
        EXPECT_GE(double(agree), kAgreeShare * double(f.rays.size())) << agree << " of " << f.rays.size() << " rays agree";
        // A ray that lands on another texel or triangle than the reference's changes colour only
        // where the two differ; allow those few rays and a few more.
        EXPECT_GE(double(colorAgree), 0.995 * double(f.rays.size()))
            << colorAgree << " of " << f.rays.size() << " colours agree";
        if (info.name == "sphere-room") {
            EXPECT_EQ(hits, f.rays.size()) << "a closed room must give 100 % hits";
        }
    }
}

TEST_F(ExactGlTest, BounceBudgetEndsPathsOnAMirrorInBlack) {
    // Two parallel mirrors facing each other: every ray between them bounces until the budget
    // is spent, so it must end as a dark hit on a mirror, whatever the budget.
    Scene scene;
    scene.name = "mirror-corridor";
    scene.materials.push_back({.name = "mirror", .mirror = true, .reflectance = glm::vec3(0.5f)});
    for (float z : {-1.0f, 1.0f}) {
        Mesh m;
        m.name = "mirror";
        m.positions = {{-50, -50, z}, {50, -50, z}, {50, 50, z}, {-50, 50, z}};
        m.normals.assign(4, {0, 0, -z});
        m.uvs.assign(4, {0, 0});
        m.indices = {0, 1, 2, 0, 2, 3};
        scene.meshes.push_back(std::move(m));
    }
    scene.camera = {.position = {0, 0, 0.5f}, .target = {0, 0.2f, -1}, .fovYDegrees = 30.0f};
    validateScene(scene);
    for (int bounces : {1, 3}) {
        ExactMethod method{gl::ShaderSources(), {.bounces = bounces}};
        const ExactFrame f = renderExact(scene, 16, 16, method);
        ASSERT_EQ(f.rays.size(), 16u * 16u);
        for (const ReflectionRay& ray : f.rays) {
            ASSERT_EQ(f.hit[ray.pixel].w, float(RayStatus::Hit)) << "bounces " << bounces;
            ASSERT_EQ(glm::vec3(f.color[ray.pixel]), glm::vec3(0.0f)) << "bounces " << bounces;
        }
    }
    EXPECT_THROW((ExactMethod{gl::ShaderSources(), {.bounces = 0}}), Error);
}

TEST_F(ExactGlTest, SceneWithoutTrianglesBesideTheMirrorSeesTheSky) {
    // A single mirror quad under the sky: no other triangle, a one-leaf BVH, every ray leaves.
    Scene scene;
    scene.name = "lone-mirror";
    scene.materials.push_back({.name = "mirror", .mirror = true});
    Mesh m;
    m.name = "mirror";
    m.positions = {{-1, -1, 0}, {1, -1, 0}, {0, 1, 0}};
    m.normals.assign(3, {0, 0, 1});
    m.uvs.assign(3, {0, 0});
    m.indices = {0, 1, 2};
    scene.meshes.push_back(std::move(m));
    scene.camera = {.position = {0, 0, 3}, .target = {0, 0, 0}};
    validateScene(scene);
    ExactMethod method{gl::ShaderSources()};
    const ExactFrame f = renderExact(scene, 16, 16, method);
    ASSERT_FALSE(f.rays.empty());
    ASSERT_EQ(method.bvh()->nodeCount(), 1u);
    for (const ReflectionRay& ray : f.rays) EXPECT_EQ(f.hit[ray.pixel].w, float(RayStatus::Sky));
}

}  // namespace
}  // namespace cubetrace
