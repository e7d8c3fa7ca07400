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
    std::vector<glm::uvec4> info;       // ReflectionTarget::info: z = bytes read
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
    const GLuint zeroInfo[4] = {0, 0, 0, 0};
    glClearNamedFramebufferuiv(target.framebuffer.id(), GL_COLOR, 2, zeroInfo);
    method.trace({gpu, g, nullptr}, target);

    ExactFrame f;
    f.gbuffer = GBufferPass::read(g);
    f.rays = reflectionRays(f.gbuffer, scene.camera.position);
    const std::size_t n = std::size_t(w) * std::size_t(h);
    f.hit.resize(n);
    f.color.resize(n);
    glGetTextureImage(target.hit.id(), 0, GL_RGBA, GL_FLOAT, GLsizei(n * sizeof(glm::vec4)), f.hit.data());
    glGetTextureImage(target.color.id(), 0, GL_RGBA, GL_FLOAT, GLsizei(n * sizeof(glm::vec4)), f.color.data());
    f.info.resize(n);
    glGetTextureImage(target.info.id(), 0, GL_RGBA_INTEGER, GL_UNSIGNED_INT, GLsizei(n * sizeof(glm::uvec4)), f.info.data());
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

// ---- bytes read per ray -------------------------------------------------------------------

/// What the exact method's path reads, modelled on the CPU over the same flat BVH and triangle
/// arrays: bvh.glsl's ordered walk (a node per box test and per node entered, a triangle per
/// triangle test, the triangle and its attributes per shaded hit) with its box and triangle
/// tests in float, and exact.comp.glsl's bounce rule. A model of the shader's order of work to
/// check its count against, not a tracer anything else uses.
///
/// Some decisions of the walk are a matter of rounding: two children entered at the same
/// distance (a wall split into coplanar leaves: which one first decides what the other's
/// culling skips), a box or a triangle edge grazed, a pending node that starts just at the
/// closest hit. The GPU rounds the same ray's arithmetic a few ulps apart (its own normalize,
/// reflect and possibly fused multiply-adds), so such a ray may take the other branch there.
/// The model flags a path that met one within kClose, relative.
class BytesModel {
public:
    explicit BytesModel(const Scene& scene)
        : scene_(scene), input_(gatherTriangles(scene)), bvh_(buildBvh(input_)), arrays_(makeBvhGpuArrays(scene, input_, bvh_)) {}

    const FlatBvh& bvh() const { return bvh_; }

    struct Path {
        std::uint64_t bytes = 0;
        bool close = false;  ///< some decision was within rounding of going the other way
    };

    Path path(glm::vec3 origin, glm::vec3 dir, int bounces) const {
        Path out;
        std::uint64_t& bytes = out.bytes;
        for (int mirrors = 1;; ++mirrors) {
            const Hit h = closestHit(origin, dir, 3.0e38f, bytes, out.close);
            if (h.triangle < 0) return out;
            bytes += sizeof(GpuBvhTriangle) + sizeof(GpuBvhAttributes);  // bvhSurface
            const GpuBvhTriangle& t = arrays_.triangles[std::size_t(h.triangle)];
            const GpuBvhAttributes& a = arrays_.attributes[std::size_t(h.triangle)];
            if (!scene_.materials[t.material].mirror || mirrors >= bounces) return out;
            const glm::vec3 p = h.b.x * t.v0 + h.b.y * t.v1 + h.b.z * t.v2;
            glm::vec3 n = h.b.x * glm::vec3(a.normalU[0]) + h.b.y * glm::vec3(a.normalU[1]) + h.b.z * glm::vec3(a.normalU[2]);
            if (glm::dot(n, n) < 1e-12f) n = glm::cross(t.v1 - t.v0, t.v2 - t.v0);
            n = glm::normalize(n);
            if (glm::dot(n, dir) > 0.0f) n = -n;
            origin = p + rayOffset(p) * n;
            dir = glm::normalize(glm::reflect(dir, n));
        }
    }

private:
    struct Hit {
        float t;
        int triangle;
        glm::vec3 b;
    };
    struct Ray {
        glm::vec3 origin, invDir, shear;
        glm::ivec3 k;
    };

    static Ray makeRay(glm::vec3 o, glm::vec3 d) {
        Ray r{o, {}, {}, {}};
        for (int i = 0; i < 3; ++i) r.invDir[i] = 1.0f / (std::abs(d[i]) < 1e-30f ? (d[i] < 0.0f ? -1e-30f : 1e-30f) : d[i]);
        const glm::vec3 a = glm::abs(d);
        const int kz = a.x > a.y ? (a.x > a.z ? 0 : 2) : (a.y > a.z ? 1 : 2);
        int kx = (kz + 1) % 3, ky = (kx + 1) % 3;
        if (d[kz] < 0.0f) std::swap(kx, ky);
        r.k = {kx, ky, kz};
        r.shear = {d[kx] / d[kz], d[ky] / d[kz], 1.0f / d[kz]};
        return r;
    }

    static constexpr float kClose = 1e-5f;
    static bool near(float a, float b) { return std::abs(a - b) <= kClose * std::max({1.0f, std::abs(a), std::abs(b)}); }

    static bool boxTest(const Ray& r, const BvhNode& n, float tMax, float& tEntry) {
        const glm::vec3 t0 = (n.boundsMin - r.origin) * r.invDir, t1 = (n.boundsMax - r.origin) * r.invDir;
        const glm::vec3 tn = glm::min(t0, t1), tf = glm::max(t0, t1);
        tEntry = std::max(std::max(tn.x, tn.y), std::max(tn.z, 0.0f));
        const float tExit = std::min(std::min(tf.x, tf.y), tf.z) * 1.0000004f;
        return tEntry <= std::min(tExit, tMax);
    }

    void triangleTest(const Ray& r, int index, Hit& hit, bool& close) const {
        const GpuBvhTriangle& tri = arrays_.triangles[std::size_t(index)];
        const glm::vec3 a = tri.v0 - r.origin, b = tri.v1 - r.origin, c = tri.v2 - r.origin;
        const int kx = r.k.x, ky = r.k.y, kz = r.k.z;
        const float ax = a[kx] - r.shear.x * a[kz], ay = a[ky] - r.shear.y * a[kz];
        const float bx = b[kx] - r.shear.x * b[kz], by = b[ky] - r.shear.y * b[kz];
        const float cx = c[kx] - r.shear.x * c[kz], cy = c[ky] - r.shear.y * c[kz];
        const float u = cx * by - cy * bx, v = ax * cy - ay * cx, w = bx * ay - by * ax;
        // An edge value within rounding of 0 while the other two agree: inside or out is rounding.
        const float sum = std::abs(u) + std::abs(v) + std::abs(w);
        const float e[3] = {u, v, w};
        for (int i = 0; i < 3; ++i)
            close |= std::abs(e[i]) <= kClose * sum && e[(i + 1) % 3] * e[(i + 2) % 3] >= 0.0f;
        if ((u < 0.0f || v < 0.0f || w < 0.0f) && (u > 0.0f || v > 0.0f || w > 0.0f)) return;
        const float det = u + v + w;
        if (det == 0.0f) return;
        const float t = r.shear.z * (u * a[kz] + v * b[kz] + w * c[kz]) / det;
        if (!(t > 0.0f && t < hit.t)) return;
        hit = {t, index, glm::vec3(u, v, w) / det};
    }

    Hit closestHit(glm::vec3 origin, glm::vec3 dir, float tMax, std::uint64_t& bytes, bool& close) const {
        Hit hit{tMax, -1, glm::vec3(0.0f)};
        if (bvh_.nodes.empty()) return hit;
        const Ray r = makeRay(origin, dir);
        const std::vector<BvhNode>& nodes = bvh_.nodes;
        constexpr std::uint64_t kNode = sizeof(BvhNode), kTriangle = sizeof(GpuBvhTriangle);
        float tEntry;
        bytes += kNode;
        if (!boxTest(r, nodes[0], tMax, tEntry)) return hit;
        std::vector<std::pair<int, float>> stack;
        int node = 0;
        for (;;) {
            const BvhNode& n = nodes[std::size_t(node)];
            bytes += kNode;
            if (n.count > 0) {
                bytes += std::uint64_t(n.count) * kTriangle;
                for (int i = n.first; i < n.first + n.count; ++i) triangleTest(r, i, hit, close);
            } else {
                int nearer = node + 1, farther = n.first;
                float tNear, tFar;
                bytes += 2 * kNode;
                const bool hitNear = boxTest(r, nodes[std::size_t(nearer)], hit.t, tNear);
                const bool hitFar = boxTest(r, nodes[std::size_t(farther)], hit.t, tFar);
                // A box entered within rounding of the hit so far: a face the hit lies on
                // (trim's hood top bounds the hood's nodes) is entered or not by rounding.
                close |= (hitNear && near(tNear, hit.t)) || (hitFar && near(tFar, hit.t));
                if (hitNear && hitFar) {
                    // Both entered from inside (0, exactly, either way) is no tie of rounding.
                    close |= near(tNear, tFar) && !(tNear == 0.0f && tFar == 0.0f);
                    if (tFar < tNear) {
                        std::swap(nearer, farther);
                        std::swap(tNear, tFar);
                    }
                    stack.emplace_back(farther, tFar);
                    node = nearer;
                    continue;
                }
                if (hitNear || hitFar) {
                    node = hitNear ? nearer : farther;
                    continue;
                }
            }
            bool more = false;
            while (!stack.empty() && !more) {
                more = stack.back().second <= hit.t;
                close |= near(stack.back().second, hit.t);
                node = stack.back().first;
                stack.pop_back();
            }
            if (!more) return hit;
        }
    }

    const Scene& scene_;
    BvhBuildInput input_;
    FlatBvh bvh_;
    BvhGpuArrays arrays_;
};

TEST_F(ExactGlTest, BytesPerRayAreTheBvhRecordsTheWalkReadsOnEveryBuiltinScene) {
    ExactMethod method{gl::ShaderSources()};  // 3 bounces: the torus reflects itself
    for (const BuiltinSceneInfo& info : builtinScenes()) {
        const Scene scene = loadScene(info.name);
        SCOPED_TRACE(std::string(info.name));
        const BytesModel model(scene);
        // trim's chrome sends its rays down along the hood's top, the plane that bounds the
        // hood's BVH nodes: at such grazing angles which of them a ray enters is rounding on
        // most rays (a third of them within 1e-5 here), so only the sums are compared there,
        // on a 96² frame (23 mirror rays at 32²).
        const bool grazing = info.name == "trim";
        const ExactFrame f = renderExact(scene, grazing ? 96 : 32, grazing ? 96 : 32, method);
        ASSERT_FALSE(f.rays.empty());
        std::size_t close = 0;
        std::uint64_t gpuSum = 0, modelSum = 0;
        for (const ReflectionRay& ray : f.rays) {
            const BytesModel::Path m = model.path(ray.origin, ray.direction, method.bounces());
            const std::uint64_t gpu = f.info[ray.pixel].z;
            // Whole records: the root's box at least, and every size a multiple of 16.
            ASSERT_GE(gpu, sizeof(BvhNode)) << "pixel " << ray.pixel;
            ASSERT_EQ(gpu % 16, 0u) << "pixel " << ray.pixel;
            if (m.close || grazing)
                ++close;
            else
                EXPECT_EQ(gpu, m.bytes) << "pixel " << ray.pixel;
            gpuSum += gpu;
            modelSum += m.bytes;
        }
        // Rays with a decision within rounding: 13 % on sphere-room (its walls split into
        // coplanar leaves, so many rays enter two children at one distance; 6 of its 400 rays
        // took the other order on llvmpipe), at most 6 % elsewhere. 20 % keeps most rays
        // checked exactly; the sums stay within 1 % (measured 0.012 %, sphere-room).
        if (!grazing) {
            EXPECT_LE(double(close), 0.2 * double(f.rays.size())) << close << " of " << f.rays.size() << " rays";
        }
        EXPECT_NEAR(double(gpuSum), double(modelSum), 0.01 * double(modelSum));
    }
}

// One mirror triangle in z = 0 under the sky, seen from the front: the BVH is a single leaf.
Scene loneMirrorScene() {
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
    return scene;
}

TEST_F(ExactGlTest, OneTriangleSceneReadsTheRootNodeOnly) {
    // The lone mirror is the whole BVH: one leaf, flat in z = 0. Every reflected ray starts
    // just in front of it and leaves, so it misses the root's box: one node read, nothing else.
    const Scene scene = loneMirrorScene();
    ExactMethod method{gl::ShaderSources()};
    const ExactFrame f = renderExact(scene, 16, 16, method);
    ASSERT_FALSE(f.rays.empty());
    ASSERT_EQ(method.bvh()->nodeCount(), 1u);
    for (const ReflectionRay& ray : f.rays) EXPECT_EQ(f.info[ray.pixel].z, sizeof(BvhNode)) << "pixel " << ray.pixel;
    // Pixels without a ray read nothing.
    for (std::size_t i = 0; i < f.info.size(); ++i)
        if (f.gbuffer.normal[i].w < 0.5f) {
            EXPECT_EQ(f.info[i].z, 0u) << "pixel " << i;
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
    const Scene scene = loneMirrorScene();
    ExactMethod method{gl::ShaderSources()};
    const ExactFrame f = renderExact(scene, 16, 16, method);
    ASSERT_FALSE(f.rays.empty());
    ASSERT_EQ(method.bvh()->nodeCount(), 1u);
    for (const ReflectionRay& ray : f.rays) EXPECT_EQ(f.hit[ray.pixel].w, float(RayStatus::Sky));
}

}  // namespace
}  // namespace cubetrace
