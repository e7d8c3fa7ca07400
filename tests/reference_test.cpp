// The exact CPU reference: Embree tracer against closed-form reflections, bounce counting,
// sky, texture orientation; the C++ shading twin and bilinear sRGB texture sampling against
// hand-computed values.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <cubetrace/error.h>
#include <cubetrace/scene.h>

#include "reference/embree_tracer.h"
#include "reference/metrics.h"
#include "reference/rays.h"
#include "reference/shading.h"
#include "scene/mesh_builder.h"

namespace cubetrace {
namespace {

int addMaterial(Scene& scene, Material material) {
    scene.materials.push_back(std::move(material));
    return int(scene.materials.size()) - 1;
}

Material diffuse(glm::vec3 color) { return Material{.name = "diffuse", .baseColor = glm::vec4(color, 1.0f)}; }

Material mirror(glm::vec3 reflectance) {
    return Material{.name = "mirror", .mirror = true, .reflectance = reflectance};
}

std::uint32_t addMesh(Scene& scene, Mesh mesh, int material, glm::mat4 worldFromObject = glm::mat4(1.0f)) {
    mesh.material = material;
    mesh.worldFromObject = worldFromObject;
    scene.meshes.push_back(std::move(mesh));
    return std::uint32_t(scene.meshes.size() - 1);
}

// Unit directions spread evenly over the sphere (Fibonacci lattice).
std::vector<glm::vec3> sphereDirections(int count) {
    std::vector<glm::vec3> out;
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < count; ++i) {
        const double y = 1.0 - 2.0 * (i + 0.5) / count, r = std::sqrt(1.0 - y * y), phi = golden * i;
        out.push_back(glm::vec3(float(r * std::cos(phi)), float(y), float(r * std::sin(phi))));
    }
    return out;
}

void expectVec3Near(glm::vec3 actual, glm::vec3 expected, float tolerance, const char* what) {
    EXPECT_NEAR(actual.x, expected.x, tolerance) << what;
    EXPECT_NEAR(actual.y, expected.y, tolerance) << what;
    EXPECT_NEAR(actual.z, expected.z, tolerance) << what;
}

// ---- shading twin ----------------------------------------------------------------------------

TEST(ReferenceShading, ShadeSurfaceMatchesTheFormula) {
    DirectionalLight light{.direction = {0.0f, -2.0f, 0.0f}, .color = {1.0f, 0.5f, 2.0f}};  // not unit length
    const glm::vec3 ambient(0.1f, 0.2f, 0.3f), albedo(0.5f, 0.25f, 1.0f);
    // Light straight onto the normal: albedo * (ambient + color).
    expectVec3Near(shadeSurface(albedo, {0, 1, 0}, light, ambient), {0.55f, 0.175f, 2.3f}, 1e-6f, "head-on");
    // 60 degrees off the normal: lambert = cos 60 = 0.5.
    const glm::vec3 n60(std::sin(std::numbers::pi_v<float> / 3), std::cos(std::numbers::pi_v<float> / 3), 0.0f);
    expectVec3Near(shadeSurface(albedo, n60, light, ambient), {0.3f, 0.1125f, 1.3f}, 1e-6f, "60 degrees");
    // Facing away from the light: ambient only, never negative light.
    expectVec3Near(shadeSurface(albedo, {0, -1, 0}, light, ambient), {0.05f, 0.05f, 0.3f}, 1e-7f, "back side");
}

TEST(ReferenceShading, SkyRadianceMatchesTheGradient) {
    const SkyColors sky;
    expectVec3Near(skyRadiance({0, 1, 0}, sky), sky.zenith, 1e-7f, "zenith");
    expectVec3Near(skyRadiance({0, 5, 0}, sky), sky.zenith, 1e-7f, "any length");
    expectVec3Near(skyRadiance({1, 0, 0}, sky), sky.horizon, 1e-7f, "horizon");
    expectVec3Near(skyRadiance({0, -1, 0}, sky), sky.ground, 1e-7f, "nadir");
    // y = 0.25: sqrt(y) = 0.5, halfway between horizon and zenith.
    expectVec3Near(skyRadiance({std::sqrt(1.0f - 0.0625f), 0.25f, 0}, sky), 0.5f * (sky.horizon + sky.zenith), 1e-6f,
                   "y = 0.25");
    // y = -0.125: the ground colour is reached 4x as fast, so weight 0.5.
    expectVec3Near(skyRadiance({0, -0.125f, std::sqrt(1.0f - 0.015625f)}, sky), 0.5f * (sky.horizon + sky.ground), 1e-6f,
                   "y = -0.125");
    // Below y = -0.25 it is the ground colour.
    expectVec3Near(skyRadiance({1, -1, 0}, sky), sky.ground, 1e-7f, "45 degrees down");
}

TEST(ReferenceShading, TransferFunctionsMatchIec61966) {
    // Values from the IEC 61966-2-1 formulas evaluated in double precision.
    EXPECT_FLOAT_EQ(linearToSrgb(0.0f), 0.0f);
    EXPECT_FLOAT_EQ(linearToSrgb(1.0f), 1.0f);
    EXPECT_NEAR(linearToSrgb(0.5f), 0.7353570f, 1e-6f);
    EXPECT_NEAR(linearToSrgb(0.2f), 0.4845292f, 1e-6f);
    EXPECT_NEAR(linearToSrgb(0.002f), 0.02584f, 1e-7f);  // the linear toe
    EXPECT_FLOAT_EQ(linearToSrgb(2.0f), 1.0f);            // clamped
    EXPECT_FLOAT_EQ(linearToSrgb(-1.0f), 0.0f);
    EXPECT_NEAR(srgbToLinear(0.5f), 0.2140411f, 1e-6f);
    EXPECT_NEAR(srgbToLinear(128.0f / 255.0f), 0.2158605f, 1e-6f);
    EXPECT_NEAR(srgbToLinear(10.0f / 255.0f), 0.0030353f, 1e-7f);  // the linear toe
    for (float c = 0.0f; c <= 1.0f; c += 0.01f) EXPECT_NEAR(srgbToLinear(linearToSrgb(c)), c, 2e-6f) << c;
    const glm::vec3 v = linearToSrgb(glm::vec3(0.0f, 0.5f, 1.0f));
    EXPECT_NEAR(v.y, 0.7353570f, 1e-6f);
    EXPECT_EQ(unorm8(0.5f), 128);  // 127.5 rounds up
    EXPECT_EQ(unorm8(0.49f), 125);
    EXPECT_EQ(unorm8(-0.1f), 0);
    EXPECT_EQ(unorm8(1.5f), 255);
}

TEST(ReferenceShading, MaterialAlbedoUsesTheTextureOnlyWhenThereIsOne) {
    Material m = diffuse({0.5f, 0.6f, 0.8f});
    const glm::vec4 texel(0.5f, 0.25f, 1.0f, 0.0f);
    expectVec3Near(materialAlbedo(m, texel), {0.5f, 0.6f, 0.8f}, 0.0f, "untextured");
    m.texture = 0;
    expectVec3Near(materialAlbedo(m, texel), {0.25f, 0.15f, 0.8f}, 1e-7f, "textured");
}

// ---- texture sampling --------------------------------------------------------------------------

// 2 x 2, sRGB bytes, row 0 = top: red, green / blue, grey 128 with alpha 0.
Texture tinyTexture() {
    return Texture{.name = "tiny", .width = 2, .height = 2,
                   .rgba = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 128, 128, 128, 0}};
}

TEST(ReferenceShading, BilinearSamplingDecodesSrgbBeforeFiltering) {
    const LinearTexture t(tinyTexture());
    const float grey = 0.2158605f;  // srgbToLinear(128 / 255)
    // Texel centres (i + 0.5) / 2 give the texels themselves; v = 0.25 is the top row.
    expectVec3Near(glm::vec3(t.sample({0.25f, 0.25f})), {1, 0, 0}, 1e-6f, "top left");
    expectVec3Near(glm::vec3(t.sample({0.75f, 0.25f})), {0, 1, 0}, 1e-6f, "top right");
    expectVec3Near(glm::vec3(t.sample({0.25f, 0.75f})), {0, 0, 1}, 1e-6f, "bottom left");
    expectVec3Near(glm::vec3(t.sample({0.75f, 0.75f})), {grey, grey, grey}, 1e-6f, "bottom right");
    // Halfway between red and green: 0.5 of each *linear* value. Filtering the sRGB bytes first
    // would give srgbToLinear(127.5 / 255) = 0.214 instead.
    expectVec3Near(glm::vec3(t.sample({0.5f, 0.25f})), {0.5f, 0.5f, 0}, 1e-6f, "red-green edge");
    // The centre: the mean of all four; alpha is filtered linearly (1, 1, 1, 0).
    const glm::vec4 centre = t.sample({0.5f, 0.5f});
    expectVec3Near(glm::vec3(centre), glm::vec3(0.25f + 0.25f * grey), 1e-6f, "centre");
    EXPECT_NEAR(centre.a, 0.75f, 1e-6f);
    // A quarter of the way from the red centre toward blue (down): 0.75 red + 0.25 blue.
    expectVec3Near(glm::vec3(t.sample({0.25f, 0.375f})), {0.75f, 0, 0.25f}, 1e-6f, "a quarter down");
}

TEST(ReferenceShading, BilinearSamplingWrapsWithRepeat) {
    const LinearTexture t(tinyTexture());
    // u = 0 is the left edge: halfway between the left column and (wrapped) the right column.
    expectVec3Near(glm::vec3(t.sample({0.0f, 0.25f})), {0.5f, 0.5f, 0}, 1e-6f, "left edge");
    expectVec3Near(glm::vec3(t.sample({1.0f, 0.25f})), {0.5f, 0.5f, 0}, 1e-6f, "right edge");
    // v = 0 blends the top row with the bottom row.
    expectVec3Near(glm::vec3(t.sample({0.25f, 0.0f})), {0.5f, 0, 0.5f}, 1e-6f, "top edge");
    // Whole periods away, in both directions.
    expectVec3Near(glm::vec3(t.sample({-0.75f, 3.25f})), {1, 0, 0}, 1e-5f, "periods away");
    expectVec3Near(glm::vec3(t.sample({7.25f, -1.25f})), {0, 0, 1}, 1e-5f, "periods away, bottom left");
}

// ---- tracer: analytic cases ---------------------------------------------------------------------

// A mirror sphere of radius 1 (mesh 0) in a room with half extents (4, 3, 5), one colour per
// wall (meshes 1..6 in RoomWall order).
struct SphereRoom {
    Scene scene;
    glm::vec3 half{4.0f, 3.0f, 5.0f};
    SphereRoom() {
        addMesh(scene, makeUvSphere(1.0f, 48, 24), addMaterial(scene, mirror(glm::vec3(0.9f))));
        std::array<Mesh, kRoomWallCount> walls = makeRoom(half);
        for (int w = 0; w < kRoomWallCount; ++w) {
            const glm::vec3 color(0.2f + 0.1f * float(w), 0.8f - 0.1f * float(w), 0.5f);
            addMesh(scene, walls[std::size_t(w)], addMaterial(scene, diffuse(color)));
        }
        validateScene(scene);
    }
    glm::vec3 wallColor(std::uint32_t mesh) const { return glm::vec3(scene.materials[std::size_t(scene.meshes[mesh].material)].baseColor); }
};

// The room wall a ray leaving o along d meets first, by ray-plane intersection with the six
// planes: its ray parameter, mesh index (1 + RoomWall) and the runner-up parameter.
struct WallHit {
    float t;
    std::uint32_t mesh;
    glm::vec3 inwardNormal;
    float secondT;
};
WallHit closedFormWallHit(glm::vec3 o, glm::vec3 d, glm::vec3 half) {
    // RoomWall order: North (-Z), South (+Z), East (+X), West (-X), Floor (-Y), Ceiling (+Y).
    struct Plane {
        int axis;
        float sign;
        RoomWall wall;
    };
    const Plane planes[] = {{2, -1, RoomWall::North}, {2, 1, RoomWall::South}, {0, 1, RoomWall::East},
                            {0, -1, RoomWall::West},  {1, -1, RoomWall::Floor}, {1, 1, RoomWall::Ceiling}};
    WallHit best{std::numeric_limits<float>::infinity(), 0, {}, std::numeric_limits<float>::infinity()};
    for (const Plane& p : planes) {
        if (d[p.axis] * p.sign <= 0.0f) continue;
        const float t = (p.sign * half[p.axis] - o[p.axis]) / d[p.axis];
        if (t < best.t) {
            best.secondT = best.t;
            glm::vec3 n(0.0f);
            n[p.axis] = -p.sign;
            best = {t, 1u + std::uint32_t(p.wall), n, best.secondT};
        } else {
            best.secondT = std::min(best.secondT, t);
        }
    }
    return best;
}

TEST(ReferenceTracer, SphereInRoomMatchesClosedFormReflections) {
    const SphereRoom room;
    const ReferenceTracer tracer(room.scene);
    const glm::vec3 eye(0.7f, 0.9f, 4.2f);
    // Rays as the G-buffer would make them, but from exact points on the sphere: the
    // tessellated sphere lies inside the true one, so a ray leaving the true sphere outward
    // can only meet the walls, whose hit has a closed form.
    std::vector<ReflectionRay> rays;
    for (const glm::vec3 n : sphereDirections(4000)) {
        const glm::vec3 p = n;  // radius 1
        if (glm::dot(n, eye - p) <= 0.0f) continue;  // not visible from the eye
        const glm::vec3 d = glm::normalize(glm::reflect(glm::normalize(p - eye), n));
        rays.push_back({p + rayOffset(p) * n, d, std::uint32_t(rays.size()), 0});
    }
    ASSERT_GT(rays.size(), 1500u);
    ReferencePaths paths;
    const std::vector<ReferenceHit> hits = tracer.trace(rays, {}, paths);
    ASSERT_EQ(hits.size(), rays.size());
    int wallsChecked = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
        const ReferenceHit& h = hits[i];
        const WallHit expected = closedFormWallHit(rays[i].origin, rays[i].direction, room.half);
        ASSERT_EQ(h.status, TraceStatus::Hit) << "ray " << i;
        EXPECT_EQ(h.bounces, 0);
        const glm::vec3 p = rays[i].origin + expected.t * rays[i].direction;
        // 1e-4 of the ray length: float Embree on a ray a few units long is good to ~1e-6.
        EXPECT_LE(glm::length(h.position - p), 1e-4f * expected.t) << "ray " << i;
        EXPECT_EQ(h.origin, rays[i].origin);
        expectVec3Near(h.direction, rays[i].direction, 1e-6f, "direction");
        ASSERT_EQ(paths.path(i, h).size(), 1u);
        EXPECT_EQ(paths.path(i, h)[0].status, TraceStatus::Hit);
        EXPECT_EQ(paths.path(i, h)[0].position, h.position);
        EXPECT_EQ(paths.path(i, h)[0].mesh, h.mesh);
        // Near a room edge two walls are equally close; check the wall only where it is clear.
        if (expected.secondT > expected.t * 1.001f) {
            ++wallsChecked;
            EXPECT_EQ(h.mesh, expected.mesh) << "ray " << i;
            const glm::vec3 radiance =
                shadeSurface(room.wallColor(expected.mesh), expected.inwardNormal, room.scene.light, room.scene.ambient);
            expectVec3Near(h.radiance, radiance, 1e-5f, "wall radiance");
        }
    }
    EXPECT_GT(wallsChecked, 1000);
}

TEST(ReferenceTracer, ClosedRoomGivesOnlyHits) {
    // Watertightness: rays from anywhere inside in every direction, including along the shared
    // edges of the walls, must all end on a wall or the sphere.
    const SphereRoom room;
    const ReferenceTracer tracer(room.scene);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> uni(-1.0f, 1.0f);
    std::vector<ReflectionRay> rays;
    for (std::uint32_t i = 0; i < 50000; ++i) {
        const glm::vec3 o = 0.999f * room.half * glm::vec3(uni(rng), uni(rng), uni(rng));
        glm::vec3 d;
        do d = glm::vec3(uni(rng), uni(rng), uni(rng));
        while (glm::dot(d, d) > 1.0f || glm::dot(d, d) < 1e-4f);
        rays.push_back({o, glm::normalize(d), i, 0});
    }
    // Aim some rays exactly at room corners and edge midpoints, where triangles meet.
    for (float sx : {-1.0f, 1.0f})
        for (float sy : {-1.0f, 1.0f})
            for (float sz : {-1.0f, 0.0f, 1.0f}) {
                const glm::vec3 o(1.5f, 1.5f, 0.5f), target = room.half * glm::vec3(sx, sy, sz);
                rays.push_back({o, glm::normalize(target - o), std::uint32_t(rays.size()), 0});
            }
    std::vector<std::size_t> progress;
    const std::vector<ReferenceHit> hits =
        tracer.trace(rays, {.maxBounces = 2, .progress = [&](std::size_t done, std::size_t total) {
                                EXPECT_EQ(total, rays.size());
                                progress.push_back(done);
                            }});
    for (std::size_t i = 0; i < hits.size(); ++i) ASSERT_EQ(hits[i].status, TraceStatus::Hit) << "ray " << i;
    ASSERT_FALSE(progress.empty());
    EXPECT_EQ(progress.back(), rays.size());  // the final call reports completion
    EXPECT_TRUE(std::is_sorted(progress.begin(), progress.end()));
}

// Two facing horizontal mirrors: A at y = 0 facing up (mesh 0), B at y = 1 facing down (mesh 1),
// `width` along X. A ray leaving A at x0 at 45 degrees crosses the gap once per unit of x.
struct FacingMirrors {
    Scene scene;
    glm::vec3 reflectanceA{0.9f, 0.8f, 0.7f}, reflectanceB{0.5f, 0.6f, 0.7f};
    explicit FacingMirrors(float width) {
        addMesh(scene, makeQuad(width, 2.0f), addMaterial(scene, mirror(reflectanceA)));
        addMesh(scene, makeQuad(width, 2.0f), addMaterial(scene, mirror(reflectanceB)),
                makeTransform({.translation = {0, 1, 0}, .rotationDegrees = {180, 0, 0}}));
        validateScene(scene);
    }
};

struct Bounce {
    glm::vec3 position;
    std::uint32_t mesh;
    glm::vec3 normal;  // facing the incoming ray
};

// The path by closed form, with the same origin offset rule as the tracer (rays.h).
std::vector<Bounce> closedFormBounces(glm::vec3 o, glm::vec3 d, float halfWidth, int maxHits) {
    std::vector<Bounce> out;
    while (int(out.size()) < maxHits) {
        const bool up = d.y > 0.0f;
        const float t = ((up ? 1.0f : 0.0f) - o.y) / d.y;
        const glm::vec3 p = o + t * d;
        if (std::abs(p.x) > halfWidth) break;
        const glm::vec3 n(0.0f, up ? -1.0f : 1.0f, 0.0f);
        out.push_back({p, up ? 1u : 0u, n});
        o = p + rayOffset(p) * n;
        d = glm::reflect(d, n);
    }
    return out;
}

TEST(ReferenceTracer, FacingMirrorsBounceUntilTheBudgetIsSpent) {
    const FacingMirrors mirrors(40.0f);  // long enough that no path below leaves them
    const ReferenceTracer tracer(mirrors.scene);
    const glm::vec3 start(-19.75f, 0.0f, 0.0f);  // hits at x = k + 0.25: far from triangle edges
    const glm::vec3 o = start + rayOffset(start) * glm::vec3(0, 1, 0), d = glm::normalize(glm::vec3(1, 1, 0));
    for (int maxBounces = 1; maxBounces <= kMaxReferenceBounces; ++maxBounces) {
        SCOPED_TRACE(maxBounces);
        std::vector<ReferenceVertex> path(static_cast<std::size_t>(maxBounces));
        const ReferenceHit h = tracer.tracePath(o, d, maxBounces, path);
        const std::vector<Bounce> expected = closedFormBounces(o, d, 20.0f, maxBounces);
        ASSERT_EQ(int(expected.size()), maxBounces);
        // maxBounces reflections in all, the G-buffer mirror's included: maxBounces - 1 extra,
        // and the last segment ends on a mirror with the budget spent, which shows black.
        EXPECT_EQ(h.status, TraceStatus::Hit);
        EXPECT_EQ(h.bounces, maxBounces - 1);
        EXPECT_EQ(h.radiance, glm::vec3(0.0f));
        EXPECT_EQ(h.mesh, expected.back().mesh);
        for (int k = 0; k < maxBounces; ++k) {
            EXPECT_EQ(path[std::size_t(k)].status, TraceStatus::Hit) << "segment " << k;
            EXPECT_EQ(path[std::size_t(k)].mesh, expected[std::size_t(k)].mesh) << "segment " << k;
            // Each segment is sqrt(2) long: 1e-4 relative of the path so far.
            EXPECT_LE(glm::length(path[std::size_t(k)].position - expected[std::size_t(k)].position), 1e-4f * float(k + 1))
                << "segment " << k;
        }
        EXPECT_EQ(h.position, path[std::size_t(h.bounces)].position);
        if (maxBounces > 1) {
            // The final segment starts at the previous bounce, offset off the mirror (rays.h).
            const Bounce& last = expected[std::size_t(maxBounces - 2)];
            EXPECT_LE(glm::length(h.origin - (last.position + rayOffset(last.position) * last.normal)), 1e-4f * float(maxBounces));
        }
    }
    EXPECT_THROW(tracer.tracePath(o, d, 0), Error);
    EXPECT_THROW(tracer.tracePath(o, d, kMaxReferenceBounces + 1), Error);
}

TEST(ReferenceTracer, ShortMirrorsLetThePathEscapeToTheSky) {
    const FacingMirrors mirrors(6.0f);  // x in [-3, 3]
    const ReferenceTracer tracer(mirrors.scene);
    const glm::vec3 start(-2.75f, 0.0f, 0.0f);
    const glm::vec3 o = start + rayOffset(start) * glm::vec3(0, 1, 0), d = glm::normalize(glm::vec3(1, 1, 0));
    // Mirror hits at x = -1.75 (B), -0.75 (A), 0.25 (B), 1.25 (A), 2.25 (B), then x = 3.25 is past
    // the edge: five bounces after the G-buffer mirror, then the sky, heading down.
    const std::vector<Bounce> expected = closedFormBounces(o, d, 3.0f, 100);
    ASSERT_EQ(expected.size(), 5u);
    for (int maxBounces : {6, 8}) {
        SCOPED_TRACE(maxBounces);
        std::vector<ReferenceVertex> path(static_cast<std::size_t>(maxBounces));
        const ReferenceHit h = tracer.tracePath(o, d, maxBounces, path);
        EXPECT_EQ(h.status, TraceStatus::Sky);
        EXPECT_EQ(h.bounces, 5);
        EXPECT_EQ(h.mesh, kNoMesh);
        EXPECT_EQ(path[5].status, TraceStatus::Sky);
        for (int k = 0; k < 5; ++k) EXPECT_EQ(path[std::size_t(k)].mesh, expected[std::size_t(k)].mesh);
        const glm::vec3 down = glm::normalize(glm::vec3(1, -1, 0));
        expectVec3Near(h.direction, down, 1e-6f, "final direction");
        const glm::vec3 rA = mirrors.reflectanceA, rB = mirrors.reflectanceB;
        expectVec3Near(h.radiance, rB * rA * rB * rA * rB * skyRadiance(down), 1e-6f, "radiance");
    }
    // One reflection fewer in the budget: the path stops on the fifth mirror, black.
    const ReferenceHit h = tracer.tracePath(o, d, 5);
    EXPECT_EQ(h.status, TraceStatus::Hit);
    EXPECT_EQ(h.bounces, 4);
    EXPECT_EQ(h.mesh, 1u);
    EXPECT_EQ(h.radiance, glm::vec3(0.0f));
}

TEST(ReferenceTracer, BatchTraceMatchesSinglePaths) {
    // Starts along the short mirrors give 0 to 5 bounces; a budget of 4 caps some of them.
    const FacingMirrors mirrors(6.0f);
    const ReferenceTracer tracer(mirrors.scene);
    std::vector<ReflectionRay> rays;
    for (int i = 0; i < 2000; ++i) {
        const glm::vec3 start(-2.9f + 5.8f * float(i) / 2000.0f, 0.0f, 0.0f);
        rays.push_back({start + rayOffset(start) * glm::vec3(0, 1, 0), glm::normalize(glm::vec3(1, 1, 0)), std::uint32_t(i), 0});
    }
    ReferencePaths paths;
    const std::vector<ReferenceHit> batch = tracer.trace(rays, {.maxBounces = 4}, paths);
    const std::vector<ReferenceHit> serial = tracer.trace(rays, {.maxBounces = 4, .threads = 1});
    ASSERT_EQ(paths.vertices.size(), rays.size() * 4);
    std::vector<int> bounceCounts(4, 0);
    for (std::size_t i = 0; i < rays.size(); ++i) {
        std::vector<ReferenceVertex> path(4);
        const ReferenceHit single = tracer.tracePath(rays[i].origin, rays[i].direction, 4, path);
        const ReferenceHit& h = batch[i];
        ASSERT_EQ(h.bounces, single.bounces);
        ++bounceCounts[std::size_t(h.bounces)];
        EXPECT_EQ(h.status, single.status);
        EXPECT_EQ(h.radiance, single.radiance);
        EXPECT_EQ(h.bounces, serial[i].bounces);
        EXPECT_EQ(h.position, serial[i].position);
        const std::span<const ReferenceVertex> batchPath = paths.path(i, h);
        ASSERT_EQ(batchPath.size(), std::size_t(h.bounces) + 1);
        for (std::size_t k = 0; k < batchPath.size(); ++k) {
            EXPECT_EQ(batchPath[k].position, path[k].position);
            EXPECT_EQ(batchPath[k].status, path[k].status);
        }
    }
    for (int b = 0; b < 4; ++b) EXPECT_GT(bounceCounts[std::size_t(b)], 100) << b << " bounces";
}

TEST(ReferenceTracer, RaysLeavingAnOpenSceneSeeTheSky) {
    Scene scene;
    const glm::vec3 color(0.3f, 0.6f, 0.9f);
    addMesh(scene, makeUvSphere(1.0f, 32, 16), addMaterial(scene, diffuse(color)));
    const ReferenceTracer tracer(scene);
    const glm::vec3 o(0.0f, 0.0f, 3.0f);
    std::vector<ReflectionRay> rays;
    for (const glm::vec3 d : sphereDirections(500)) rays.push_back({o, d, std::uint32_t(rays.size()), 0});
    const std::vector<ReferenceHit> hits = tracer.trace(rays);
    int sky = 0, hit = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
        const glm::vec3 d = rays[i].direction;
        // Directions clearly inside or outside the sphere's cone as seen from o (half angle
        // asin(1/3) = 19.47 degrees; the tessellation shrinks it by well under a degree).
        const float cosToCentre = -d.z;
        if (cosToCentre < std::cos(glm::radians(21.0f))) {
            ++sky;
            EXPECT_EQ(hits[i].status, TraceStatus::Sky) << "ray " << i;
            EXPECT_EQ(hits[i].bounces, 0);
            expectVec3Near(hits[i].radiance, skyRadiance(d), 1e-6f, "sky radiance");
            EXPECT_TRUE(std::isinf(hits[i].position.x));
        } else if (cosToCentre > std::cos(glm::radians(18.0f))) {
            ++hit;
            ASSERT_EQ(hits[i].status, TraceStatus::Hit) << "ray " << i;
            EXPECT_EQ(hits[i].mesh, 0u);
            EXPECT_NEAR(glm::length(hits[i].position), 1.0f, 0.01f);  // on the 32 x 16 sphere
        }
    }
    EXPECT_GT(sky, 400);
    EXPECT_GT(hit, 5);

    // A scene without any geometry is all sky.
    const ReferenceTracer empty(Scene{});
    for (const ReferenceHit& h : empty.trace(rays)) EXPECT_EQ(h.status, TraceStatus::Sky);
}

TEST(ReferenceTracer, TexturedHitsFollowTheGpuTextureOrientation) {
    // A 2 x 2 quad on y = 0 with the tiny texture: u = x / 2 + 0.5, and v = 0 (the image's top
    // row) at the -Z edge (makeQuad). Rays straight down at texel centres read single texels.
    Scene scene;
    scene.textures.push_back(tinyTexture());
    Material m = diffuse({1.0f, 0.5f, 0.25f});
    m.texture = 0;
    addMesh(scene, makeQuad(2.0f, 2.0f), addMaterial(scene, m));
    scene.light = {.direction = {0, -1, 0}, .color = glm::vec3(1.0f)};
    scene.ambient = glm::vec3(0.25f);
    validateScene(scene);
    const ReferenceTracer tracer(scene);
    const auto radianceAt = [&](float x, float z) {
        const ReferenceHit h = tracer.tracePath({x, 1.0f, z}, {0, -1, 0}, 1);
        EXPECT_EQ(h.status, TraceStatus::Hit);
        return h.radiance;
    };
    const glm::vec3 base(1.0f, 0.5f, 0.25f);
    const float lit = 1.25f;  // ambient + light, head-on
    expectVec3Near(radianceAt(-0.5f, -0.5f), base * glm::vec3(1, 0, 0) * lit, 1e-5f, "top left texel is red");
    expectVec3Near(radianceAt(0.5f, -0.5f), base * glm::vec3(0, 1, 0) * lit, 1e-5f, "top right texel is green");
    expectVec3Near(radianceAt(-0.5f, 0.5f), base * glm::vec3(0, 0, 1) * lit, 1e-5f, "bottom left texel is blue");
    expectVec3Near(radianceAt(0.0f, -0.5f), base * glm::vec3(0.5f, 0.5f, 0) * lit, 1e-5f, "filtered between");
    // Seen from below the normal faces the ray: the light is behind, ambient only.
    const ReferenceHit below = tracer.tracePath({-0.5f, -1.0f, -0.5f}, {0, 1, 0}, 1);
    expectVec3Near(below.radiance, base * glm::vec3(1, 0, 0) * 0.25f, 1e-5f, "from below");
}

TEST(ReferenceTracer, GeometryIdIsTheMeshIndexAndNormalsFaceTheRay) {
    Scene scene;
    const int material = addMaterial(scene, diffuse(glm::vec3(0.5f)));
    Mesh empty;
    empty.name = "empty";
    addMesh(scene, empty, material);  // no triangles: index 0 stays unused
    addMesh(scene, makeQuad(2.0f, 2.0f), material, makeTransform({.translation = {0, 0, 0}}));
    addMesh(scene, makeQuad(2.0f, 2.0f), material, makeTransform({.translation = {0, -1, 0}}));
    const ReferenceTracer tracer(scene);
    SurfaceHit hit;
    ASSERT_TRUE(tracer.intersect({0.2f, 1.0f, 0.3f}, {0, -1, 0}, hit));
    EXPECT_EQ(hit.mesh, 1u);
    EXPECT_NEAR(hit.t, 1.0f, 1e-6f);
    expectVec3Near(hit.normal, {0, 1, 0}, 1e-6f, "from above");
    EXPECT_NEAR(hit.uv.x, 0.6f, 1e-6f);  // u = x / 2 + 0.5
    EXPECT_NEAR(hit.uv.y, 0.65f, 1e-6f);  // v = z / 2 + 0.5
    ASSERT_TRUE(tracer.intersect({0.2f, -0.5f, 0.3f}, {0, 1, 0}, hit));
    EXPECT_EQ(hit.mesh, 1u);
    expectVec3Near(hit.normal, {0, -1, 0}, 1e-6f, "from below");
    ASSERT_TRUE(tracer.intersect({0.2f, -0.5f, 0.3f}, {0, -1, 0}, hit));
    EXPECT_EQ(hit.mesh, 2u);
    EXPECT_FALSE(tracer.intersect({0.2f, -1.5f, 0.3f}, {0, -1, 0}, hit));
}

TEST(ReferenceTracer, ReferenceImageComposesLikeTheComposePass) {
    Scene scene;
    const int m = addMaterial(scene, mirror({0.5f, 1.0f, 0.25f}));
    addMesh(scene, makeQuad(1.0f, 1.0f), m);
    const Image rendered{2, 2, std::vector<std::uint8_t>(16, 7)};
    // Pixel 1 in GL order is (x = 1, row 0 from the bottom) = image row 1, column 1.
    const std::vector<ReflectionRay> rays = {{{0, 0, 0}, {0, 1, 0}, 1, 0}};
    ReferenceHit hit;
    hit.radiance = {0.4f, 0.5f, 2.0f};
    const Image out = referenceImage(scene, rendered, rays, std::vector<ReferenceHit>{hit});
    const std::uint8_t* p = &out.rgba[4 * 3];
    // reflectance * radiance = (0.2, 0.5, 0.5); sRGB 0.4845 and 0.7354 of 255, rounded.
    EXPECT_EQ(p[0], 124);
    EXPECT_EQ(p[1], 188);
    EXPECT_EQ(p[2], 188);
    EXPECT_EQ(p[3], 255);
    for (int i = 0; i < 12; ++i) EXPECT_EQ(out.rgba[std::size_t(i)], 7) << "untouched byte " << i;
}

}  // namespace
}  // namespace cubetrace
