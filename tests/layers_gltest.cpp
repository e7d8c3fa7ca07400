// Layered probes (--layers): the bake against brute-force ray casts per layer and texel, a ray
// that passes behind a box as seen from the probe (unknown with one layer, the wall behind with
// more), rays that hit a wall just inside its edge against the sky (not sky), texel planes that
// are the facets' own on a coarse smooth-shaded mesh, an answer from behind that needs a second
// probe, a hit at a silhouette that two probes confirm, no false hit from a probe inside a closed
// solid, and a ray behind every layer that leaves the box of the probes' contents (sky, not
// unknown).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include <cubetrace/compare.h>
#include <cubetrace/renderer.h>

#include "passes/cube_math.h"
#include "passes/gpu_scene.h"
#include "passes/probes.h"
#include "passes/reflection_target.h"
#include "reference/embree_tracer.h"
#include "reference/rays.h"
#include "scene/mesh_builder.h"
#include "testsupport/gl_fixture.h"
#include "testsupport/test_scenes.h"

namespace cubetrace {
namespace {

class LayersGlTest : public test::GlTest {};

constexpr glm::vec3 kRoomHalf(4.0f);
constexpr glm::vec3 kBoxCenter(0.0f, 0.0f, -2.0f);
constexpr glm::vec3 kBoxHalf(0.5f);

/// A room (inward walls) with a closed box on the -Z side of the origin.
Scene boxInRoom() {
    Scene s;
    s.name = "box-in-room";
    s.materials.push_back({.name = "wall", .baseColor = glm::vec4(0.8f)});
    s.materials.push_back({.name = "box", .baseColor = glm::vec4(0.8f, 0.2f, 0.1f, 1.0f)});
    for (Mesh m : makeRoom(kRoomHalf)) {
        m.material = 0;
        s.meshes.push_back(std::move(m));
    }
    Mesh box = makeBox(kBoxHalf);
    box.name = "box";
    box.material = 1;
    box.worldFromObject = glm::translate(glm::mat4(1.0f), kBoxCenter);
    s.meshes.push_back(std::move(box));
    return s;
}

struct Crossing {
    float t;
    glm::vec3 normal;  // the surface's own (outward) normal
};

/// Every surface the ray from c along unit d meets, nearest first: the box's entry and exit
/// (slab test) and the room wall it leaves through.
std::vector<Crossing> crossings(glm::vec3 c, glm::vec3 d) {
    std::vector<Crossing> out;
    float tNear = -INFINITY, tFar = INFINITY;
    int axisNear = -1, axisFar = -1;
    for (int i = 0; i < 3; ++i) {
        const float lo = kBoxCenter[i] - kBoxHalf[i], hi = kBoxCenter[i] + kBoxHalf[i];
        if (d[i] == 0.0f) {
            if (c[i] < lo || c[i] > hi) tNear = INFINITY;
            continue;
        }
        float a = (lo - c[i]) / d[i], b = (hi - c[i]) / d[i];
        if (a > b) std::swap(a, b);
        if (a > tNear) tNear = a, axisNear = i;
        if (b < tFar) tFar = b, axisFar = i;
    }
    if (tNear < tFar && tNear > 0.0f) {
        glm::vec3 nIn(0.0f), nOut(0.0f);
        nIn[axisNear] = d[axisNear] > 0.0f ? -1.0f : 1.0f;
        nOut[axisFar] = d[axisFar] > 0.0f ? 1.0f : -1.0f;
        out.push_back({tNear, nIn});
        out.push_back({tFar, nOut});
    }
    float tWall = INFINITY;
    int axisWall = 0;
    for (int i = 0; i < 3; ++i) {
        if (d[i] == 0.0f) continue;
        const float t = ((d[i] > 0.0f ? kRoomHalf[i] : -kRoomHalf[i]) - c[i]) / d[i];
        if (t < tWall) tWall = t, axisWall = i;
    }
    glm::vec3 nWall(0.0f);
    nWall[axisWall] = d[axisWall] > 0.0f ? -1.0f : 1.0f;  // inward
    out.push_back({tWall, nWall});
    return out;
}

TEST_F(LayersGlTest, EveryLayerMatchesBruteForceRayCasts) {
    const Scene scene = boxInRoom();
    const int size = 32, layers = 4;
    const glm::vec3 center(0.3f, 0.2f, 0.1f);
    GpuScene gpu(scene);
    ProbeBakePass bake{gl::ShaderSources()};
    ProbeSet probes = bake.makeTarget(scene, makeProbes(scene, {center}), size, layers);
    bake.run(gpu, probes);
    std::size_t texels = 0, checked = 0, wrong = 0, deep = 0;
    for (int layer = 0; layer < layers; ++layer)
        for (int face = 0; face < 6; ++face) {
            const std::vector<ProbeTexel> got = ProbeBakePass::readSurface(probes, 0, face, layer);
            for (int j = 0; j < size; ++j)
                for (int i = 0; i < size; ++i) {
                    const glm::vec3 d = glm::normalize(cubeFaceDirection(face, (i + 0.5f) / size, (j + 0.5f) / size));
                    const std::vector<Crossing> want = crossings(center, d);
                    const ProbeTexel& t = got[std::size_t(j * size + i)];
                    ++texels;
                    if (layer >= int(want.size())) {
                        // Fewer surfaces than layers along this direction: the layer is empty.
                        wrong += !std::isinf(t.distance);
                        continue;
                    }
                    const Crossing& w = want[std::size_t(layer)];
                    ++checked;
                    deep += layer > 0;
                    const glm::vec3 towardC = glm::dot(w.normal, -d) >= 0.0f ? w.normal : -w.normal;
                    const bool ok = std::abs(t.distance - w.t) <= 1e-3f * w.t && glm::dot(t.normal, towardC) >= 0.999f &&
                                    t.backFacing == (glm::dot(w.normal, -d) < 0.0f) && !t.mirror;
                    wrong += !ok;
                }
        }
    ASSERT_EQ(texels, std::size_t(layers * 6 * size * size));
    EXPECT_GT(deep, 100u) << "the box must put surfaces on layers 1 and 2";
    // The rasterizer samples each texel at its centre, as the ray casts do; only a texel whose
    // centre ray grazes a box edge may disagree (a handful of 24k).
    EXPECT_LE(wrong, checked / 500) << wrong << " of " << checked << " texels differ";
}

/// The box-in-room scene with a mirror sphere beside the probe: many of its reflected rays
/// pass the box and end on the north wall in the box's shadow as seen from the probe.
Scene mirrorBesideBox() {
    Scene s = boxInRoom();
    s.materials.push_back({.name = "chrome", .mirror = true});
    Mesh sphere = makeUvSphere(0.6f, 64, 32);
    sphere.name = "mirror";
    sphere.material = 2;
    sphere.worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(1.6f, 0.0f, 0.6f));
    s.meshes.push_back(std::move(sphere));
    s.camera = {.position = glm::vec3(0.2f, 0.3f, 3.8f), .target = glm::vec3(1.6f, 0.0f, 0.6f), .fovYDegrees = 30.0f};
    return s;
}

/// mirrorBesideBox with the box replaced by a single-sided panel in its front face's place,
/// facing +Z (toward the probe and the mirror) or -Z (away from them).
Scene mirrorBesideAPanel(bool facingTheProbe) {
    Scene scene = mirrorBesideBox();
    Mesh panel = makeQuad(2.0f * kBoxHalf.x, 2.0f * kBoxHalf.y);
    panel.name = "panel";
    panel.material = 1;
    // makeQuad faces +Y in the XZ plane: stand it up at the box's front.
    panel.worldFromObject = glm::rotate(glm::translate(glm::mat4(1.0f), kBoxCenter + glm::vec3(0.0f, 0.0f, kBoxHalf.z)),
                                        glm::radians(facingTheProbe ? 90.0f : -90.0f), glm::vec3(1.0f, 0.0f, 0.0f));
    for (Mesh& m : scene.meshes)
        if (m.name == "box") m = panel;
    return scene;
}

struct Behind {
    std::size_t rays = 0, unresolved = 0, correct = 0;
    std::size_t behindLayers = 0;  ///< unresolved rays the probe left unknown as behind all its layers
};

/// The rays whose exact hit is on the north wall where the probe at the origin sees the box.
Behind raysBehindTheBox(const Scene& scene, int layers) {
    RenderOptions o{.width = 96, .height = 96, .probeSize = 128, .method = "cubetrace", .probes = {glm::vec3(0.0f)},
                    .layers = layers, .unresolved = "flag"};
    Renderer renderer(scene, o);
    FrameCapture c;
    FrameStats stats;
    renderer.render(&stats, &c);
    // The stats count hits per layer of the set, deeper layers that answered nothing included.
    EXPECT_EQ(stats.rays.layerHits.size(), std::size_t(layers));
    Behind b;
    for (const ReflectionRay& ray : reflectionRays(c)) {
        // The exact hit: the mirror sphere is convex and the ray leaves it, so box or wall.
        const std::vector<Crossing> x = crossings(ray.origin, ray.direction);
        if (x.size() != 1) continue;  // the ray meets the box itself
        const glm::vec3 hit = ray.origin + x[0].t * ray.direction;
        if (hit.z > -kRoomHalf.z + 1e-3f) continue;  // not the north wall
        if (crossings(glm::vec3(0.0f), glm::normalize(hit)).size() != 3) continue;  // the probe sees it
        ++b.rays;
        const glm::vec4 h = c.hit[ray.pixel];
        b.unresolved += h.w == float(RayStatus::Unresolved);
        b.correct += h.w == float(RayStatus::Hit) && glm::length(glm::vec3(h) - hit) <= 0.01f * x[0].t;
        b.behindLayers += h.w == float(RayStatus::Unresolved) && unpackRayInfo(c.info[ray.pixel].y).why == UnknownReason::BehindLayers;
    }
    return b;
}

TEST_F(LayersGlTest, RayBehindTheBoxIsUnknownWithOneLayerAndTheWallWithMore) {
    const Scene scene = mirrorBesideBox();
    const Behind one = raysBehindTheBox(scene, 1);
    ASSERT_GE(one.rays, 20u) << "the view must reflect the box's shadow";
    // One layer: the probe sees the box, not what lies behind it. No probe may answer there,
    // and the ray's info says why: behind the probe's only layer, but for the few that graze
    // the box's outline as the probe sees it, where the walk stops at the edge first (26 of 28).
    EXPECT_EQ(one.unresolved, one.rays);
    EXPECT_GE(double(one.behindLayers), 0.85 * double(one.rays)) << one.behindLayers << " of " << one.rays;
    // Behind a closed box the wall is the third surface (box front, box back, wall): two
    // layers end at the box's back face and must still say unknown, three or more see the
    // wall, hit within the 1 % tolerance, on all but the rays that graze the box's outline as
    // the probe sees it (a texel's uncertainty: unknown, never a wrong hit).
    const Behind two = raysBehindTheBox(scene, 2);
    ASSERT_EQ(two.rays, one.rays);
    EXPECT_EQ(two.unresolved, two.rays);
    for (int layers : {3, 4}) {
        const Behind more = raysBehindTheBox(scene, layers);
        ASSERT_EQ(more.rays, one.rays);
        EXPECT_GE(double(more.correct), 0.85 * double(more.rays)) << layers << " layers: " << more.correct << " of " << more.rays;
        EXPECT_EQ(more.correct + more.unresolved, more.rays) << layers << " layers: a wrong hit";
    }
}

TEST_F(LayersGlTest, RayBehindAnOpenPanelNeedsTwoLayers) {
    // The box's front face alone, a single-sided panel: no back face, so the space behind it is
    // free and the wall is the second surface. crossings() still treats the box as solid, so
    // the rays are picked as behind the box's volume; those that pass through where the box
    // was now reach the wall too, and are left out.
    const Scene scene = mirrorBesideAPanel(true);
    const Behind one = raysBehindTheBox(scene, 1);
    ASSERT_GE(one.rays, 20u);
    EXPECT_EQ(one.unresolved, one.rays);
    const Behind two = raysBehindTheBox(scene, 2);
    EXPECT_GE(double(two.correct), 0.85 * double(two.rays)) << two.correct << " of " << two.rays;
    EXPECT_EQ(two.correct + two.unresolved, two.rays) << "a wrong hit";
}

TEST_F(LayersGlTest, RaysBesideAWallsEdgeAreNotCalledSky) {
    // panel: the textured wall behind the camera ends against the sky at its top and sides.
    // Reflected rays that hit it just inside its edge, where the probe's texel centre sees
    // sky, ran on through empty texels and came out as sky: 8 of the 6.3k rays at CI size
    // (39 at 256², 47 at 256² with 512² probes) before the besideSurface rule, 1 after it
    // (with 512² probes, 1 of 24.7k). Both walks, with the default fallback, so every ray the
    // rule hands over is answered exactly.
    const Scene scene = loadScene("panel");
    for (const char* method : {"cubetrace", "cubetrace-dda"}) {
        const RenderOptions o{.width = 128, .height = 128, .probeSize = 128, .method = method};
        const CompareResult r = compareWithReference(scene, o);
        ASSERT_GT(r.mirrorPixels, 5000u);
        EXPECT_LE(r.missedHits, 0.0005) << method << ": " << r.missedHits * double(r.mirrorPixels) << " rays";
    }
}

TEST_F(LayersGlTest, TheProbesAnswerRaysAtAWallsEdgeToAQuarterTexel) {
    // The rays of the test above, and those that pass just over the wall's edge, are neither
    // hits nor sky to the texel-wide rules: they lie between a texel centre that sees the wall
    // and one that sees sky. The silhouette pass's sub-samples (a quarter texel) answer most of
    // them. Probes alone at CI size: 90 of 6170 rays unresolved (1.46 %) with the texel-wide
    // rules, 69 (1.12 %) with the sub-samples, false hits the same (0.52 %: elsewhere). Most of
    // the rest are hits that 128² texels cannot place within 1 % (PROBE_HIT_PRECISION: without
    // that rule 54 and 33 rays, false hits 0.83 %). At 256x256 with 512² probes
    // (docs/tracing.md): 0.26 % -> 0.11 % unresolved.
    const Scene scene = loadScene("panel");
    for (const char* method : {"cubetrace", "cubetrace-dda"}) {
        const RenderOptions o{.width = 128, .height = 128, .probeSize = 128, .method = method, .unresolved = "flag"};
        const CompareResult r = compareWithReference(scene, o);
        ASSERT_GT(r.mirrorPixels, 5000u);
        EXPECT_LE(r.unresolved, 0.013) << method << ": " << r.unresolved * double(r.mirrorPixels) << " rays";
        EXPECT_LE(r.falseHits, 0.007) << method << ": " << r.falseHits * double(r.mirrorPixels) << " rays";
    }
}

struct FromBehind {
    std::size_t rays = 0, unresolved = 0, correct = 0;
    std::size_t saidFromBehind = 0;  ///< unresolved with UnknownReason::FromBehind
};

/// The rays of `scene` (mirrorBesideBox with the box replaced by a panel facing away from the
/// mirror, at the box's front) whose exact hit is the panel, met from behind.
FromBehind raysOntoThePanelsBack(const Scene& scene, std::vector<glm::vec3> probes, const std::string& unresolved) {
    RenderOptions o{.width = 96, .height = 96, .probeSize = 128, .method = "cubetrace", .probes = std::move(probes),
                    .layers = 2, .unresolved = unresolved};
    Renderer renderer(scene, o);
    FrameCapture c;
    renderer.render(nullptr, &c);
    const float z = kBoxCenter.z + kBoxHalf.z;
    FromBehind b;
    for (const ReflectionRay& ray : reflectionRays(c)) {
        if (!(ray.direction.z < 0.0f)) continue;
        const float t = (z - ray.origin.z) / ray.direction.z;
        const glm::vec3 hit = ray.origin + t * ray.direction;
        // Inside the panel, away from its edges (a texel's uncertainty there).
        if (std::abs(hit.x - kBoxCenter.x) > 0.9f * kBoxHalf.x || std::abs(hit.y - kBoxCenter.y) > 0.9f * kBoxHalf.y) continue;
        ++b.rays;
        const glm::vec4 h = c.hit[ray.pixel];
        b.unresolved += h.w == float(RayStatus::Unresolved);
        b.correct += h.w == float(RayStatus::Hit) && glm::length(glm::vec3(h) - hit) <= 0.01f * t;
        b.saidFromBehind += h.w == float(RayStatus::Unresolved) && unpackRayInfo(c.info[ray.pixel].y).why == UnknownReason::FromBehind;
    }
    return b;
}

TEST_F(LayersGlTest, AHitFromBehindStandsOnlyWhenASecondProbeGivesIt) {
    // A single-sided panel that faces away from the mirror: the reflected rays meet its back.
    // A ray through free space meets a closed solid's outside first, so a probe's answer from
    // behind is either such an open surface or a surface the walk reached past a nearer one
    // it missed (reflection_path.glsl, fromBehind): with one probe it is unknown, with a
    // second probe that gives the same answer it stands.
    const Scene scene = mirrorBesideAPanel(false);
    const glm::vec3 a(0.0f), b(-0.6f, 0.5f, 0.2f);
    const FromBehind one = raysOntoThePanelsBack(scene, {a}, "flag");
    ASSERT_GE(one.rays, 20u) << "the view must reflect the panel";
    EXPECT_EQ(one.unresolved, one.rays);
    EXPECT_EQ(one.saidFromBehind, one.rays);
    const FromBehind two = raysOntoThePanelsBack(scene, {a, b}, "flag");
    ASSERT_EQ(two.rays, one.rays);
    EXPECT_GE(double(two.correct), 0.85 * double(two.rays)) << two.correct << " of " << two.rays;
    EXPECT_EQ(two.correct + two.unresolved, two.rays) << "a wrong hit";
    // The default policy: the fallback answers what one probe cannot.
    const FromBehind fallback = raysOntoThePanelsBack(scene, {a}, "exact");
    EXPECT_EQ(fallback.correct, fallback.rays);
}

/// A mirror sphere of radius 0.5 at the origin and a diffuse `ball` centred at (x, 0, 0) beside
/// it, seen by a camera that looks at the gap between them.
Scene ballBesideAMirror(Mesh ball, float x) {
    Scene s;
    s.name = "ball beside a mirror";
    s.materials = {{.name = "clay", .baseColor = glm::vec4(0.8f, 0.4f, 0.3f, 1.0f)}, {.name = "chrome", .mirror = true}};
    Mesh mirror = makeUvSphere(0.5f, 96, 48);
    mirror.name = "mirror";
    mirror.material = 1;
    ball.name = "ball";
    ball.material = 0;
    ball.worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(x, 0.0f, 0.0f));
    s.meshes = {std::move(mirror), std::move(ball)};
    s.camera = {.position = glm::vec3(1.2f, 0.3f, 2.5f), .target = glm::vec3(0.3f, 0.0f, 0.0f), .fovYDegrees = 25.0f};
    return s;
}

constexpr glm::vec3 kFarBall(2.2f, 0.0f, 1.8f);

/// A mirror sphere of radius 0.5 at the origin reflecting a diffuse ball of radius 1 at
/// kFarBall, some 2.8 m away toward the camera's right, in a room.
Scene aBallFarFromAMirror() {
    Scene s = ballBesideAMirror(makeUvSphere(1.0f, 96, 48), 0.0f);
    s.meshes[1].worldFromObject = glm::translate(glm::mat4(1.0f), kFarBall);
    s.materials.push_back({.name = "wall", .baseColor = glm::vec4(0.3f, 0.5f, 0.8f, 1.0f)});
    for (Mesh m : makeRoom(kRoomHalf)) {  // the ball's outline against a wall, not the sky
        m.material = 2;
        s.meshes.push_back(std::move(m));
    }
    s.camera = {.position = glm::vec3(0.0f, 0.2f, 3.0f), .target = glm::vec3(0.0f), .fovYDegrees = 22.0f};
    return s;
}

/// Per-pixel hits (xyz, w = RayStatus) of a render of `scene` with `probes`, unresolved rays
/// flagged (the probes alone) or as `unresolved` says.
std::vector<glm::vec4> hitsWithProbes(const Scene& scene, std::vector<glm::vec3> probes, FrameCapture* capture = nullptr,
                                      const std::string& unresolved = "flag") {
    const RenderOptions o{.width = 96, .height = 96, .probeSize = 128, .method = "cubetrace", .probes = std::move(probes),
                          .unresolved = unresolved};
    Renderer renderer(scene, o);
    FrameCapture c;
    renderer.render(nullptr, &c);
    if (capture) *capture = c;
    return c.hit;
}

TEST_F(LayersGlTest, AHitAtASilhouetteStandsWhenASecondProbePutsItAtTheSameDistance) {
    // Two probes near the ball (one between it and the mirror, one above it), 128² texels. The
    // reflected rays that graze the ball's outline as a probe sees it, or enter the ball across
    // a texel edge, meet a hit that probe cannot confirm alone (a silhouette, a solid's entry:
    // ProbeResult::candidate). Each probe alone leaves them unknown; where both put the hit at
    // the same distance (1 %), each placing it within 1 % of the segment, it stands
    // (reflection_path.glsl). Without the rule no such ray is answered. With the exact fallback
    // (the default) the fallback answers them instead: it is right more often.
    const Scene s = aBallFarFromAMirror();
    const glm::vec3 a = kFarBall + glm::vec3(-1.3f, 0.0f, -0.3f), b = kFarBall + glm::vec3(-0.3f, 1.25f, -0.5f);
    FrameCapture c;
    const std::vector<glm::vec4> both = hitsWithProbes(s, {a, b}, &c);
    const std::vector<glm::vec4> onlyA = hitsWithProbes(s, {a}), onlyB = hitsWithProbes(s, {b});
    FrameCapture withFallback;
    hitsWithProbes(s, {a, b}, &withFallback, "exact");
    const std::vector<ReflectionRay> rays = reflectionRays(c);
    const std::vector<ReferenceHit> ref = ReferenceTracer(s).trace(rays, {.maxBounces = 3});
    std::size_t unknownAlone = 0, confirmed = 0, correct = 0, toTheFallback = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
        const std::size_t px = rays[i].pixel;
        const float unresolved = float(RayStatus::Unresolved);
        if (onlyA[px].w != unresolved || onlyB[px].w != unresolved) continue;
        ++unknownAlone;
        toTheFallback += unpackRayInfo(withFallback.info[px].y).fallback;
        if (both[px].w != float(RayStatus::Hit)) continue;
        ++confirmed;
        const float segment = glm::length(ref[i].position - ref[i].origin);
        correct += ref[i].status == RayStatus::Hit && glm::length(glm::vec3(both[px]) - ref[i].position) <= 0.01f * segment;
    }
    // Measured (2026-12-22): of 5444 rays, 13 neither probe answers alone; both together answer
    // 6 of them, all within 1 % of the reference (11 without the footprint condition, which
    // keeps coarse probes out of the rule), none without the rule; with the default policy the
    // fallback answers all 13.
    ASSERT_GE(unknownAlone, 8u) << "the view must have rays neither probe answers alone";
    EXPECT_GE(confirmed, 3u) << confirmed << " of " << unknownAlone;
    EXPECT_EQ(toTheFallback, unknownAlone);
    EXPECT_GE(double(correct), 0.9 * double(confirmed)) << correct << " of " << confirmed;
}

TEST_F(LayersGlTest, AHitTheTexelsCannotPlaceWithinOnePercentOfItsSegmentIsUnknown) {
    // A mirror sphere with a diffuse ball 5 cm beside it, and one probe 3 m away: the reflected
    // rays that meet the ball are a few centimetres long, while a 64² texel there spans about
    // 7 cm, and two neighbouring texel planes of the curved ball part by more than 1 % of such
    // a segment (PROBE_HIT_PRECISION). Such hits go to the fallback instead of being shown a
    // few percent off.
    // Probes alone, of 4343 rays: false hits 2.5 % without the rule (unresolved 3.6 %), 0.8 %
    // with it (unresolved 5.9 %).
    const Scene s = ballBesideAMirror(makeUvSphere(0.3f, 96, 48), 0.85f);
    const RenderOptions o{.width = 96, .height = 96, .probeSize = 64, .method = "cubetrace", .probes = {glm::vec3(0.0f, 0.0f, 3.0f)},
                          .unresolved = "flag"};
    const CompareResult r = compareWithReference(s, o);
    ASSERT_GT(r.mirrorPixels, 1000u);
    EXPECT_LE(r.falseHits, 0.015);
}

TEST_F(LayersGlTest, TheTexelPlanesAreTheTrianglesOwnOnACoarseSmoothShadedMesh) {
    // A coarse ball (12 x 6 facets, smooth vertex normals, as most game and CAD exports are)
    // beside a mirror sphere. The exact reference meets the flat facets; a texel plane built
    // with the interpolated normal is tilted off its facet by up to half the angle between
    // facets (15 degrees here), which moves a grazing crossing far more than 1 %.
    const Scene s = ballBesideAMirror(makeUvSphere(0.35f, 12, 6), 1.0f);
    const RenderOptions o{.width = 96, .height = 96, .probeSize = 128, .method = "cubetrace", .probes = {glm::vec3(0.0f, 0.0f, 3.0f)},
                          .unresolved = "flag"};
    const CompareResult r = compareWithReference(s, o);
    ASSERT_GT(r.mirrorPixels, 1000u);
    // Probes alone, of 4343 rays: false hits 0.39 % and unresolved 4.7 % with the interpolated
    // normal's planes, 0.05 % and 4.1 % with the facets' (3.2 % before the hidden rule, which
    // hands on the rays near the ball's silhouette where a sub-sample met its facets receding).
    EXPECT_LE(r.falseHits, 0.002);
    EXPECT_LE(r.unresolved, 0.05);
}

TEST_F(LayersGlTest, ASurfaceNoTexelCentreHoldsBesideAnEdgeIsNotWalkedThrough) {
    const Scene s = test::plateBesideAnEdge();
    const RenderOptions o{.width = 96, .height = 96, .probeSize = 128, .method = "cubetrace", .probes = {glm::vec3(0.0f)},
                          .unresolved = "flag"};
    const CompareResult r = compareWithReference(s, o);
    ASSERT_GT(r.mirrorPixels, 1000u);
    // The rays that meet the plate's face cross the sliver on their way: without the hidden
    // rule they go on behind the panel to the wall (probes alone, of 2900 rays: false hits
    // 11.3 %, unresolved 0.5 %); with it the silhouette pass's sub-samples have met the plate
    // there, and they are unknown (1.6 % and 15.9 %: what is left is the plate beyond twice the
    // panel's distance, HIDDEN_REACH).
    EXPECT_LE(r.falseHits, 0.03);
}

TEST_F(LayersGlTest, ProbeInsideAClosedSolidGivesNoFalseHit) {
    // The probe sits inside a closed box (not a mirror, so it is not left out): every direction
    // starts with the box's back faces. Rays from the mirror start outside the box.
    Scene scene = mirrorBesideBox();
    Mesh shell = makeBox(glm::vec3(0.4f));
    shell.name = "shell";
    shell.material = 1;
    shell.worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(-0.3f, 0.0f, 0.5f));
    scene.meshes.push_back(std::move(shell));
    // Taking the shell's inside for free space, or its back faces for what the rays meet
    // first, would be wrong on a large share of the rays; what remains is the texel planes'
    // crease error at the box corners the rays graze (1 ray of 1356 at 64² probes): at most
    // 0.2 %.
    for (int layers : {1, 4}) {
        const RenderOptions o{.width = 64, .height = 64, .probeSize = 128, .method = "cubetrace",
                              .probes = {glm::vec3(-0.3f, 0.0f, 0.5f)}, .layers = layers, .unresolved = "flag"};
        const CompareResult r = compareWithReference(scene, o);
        ASSERT_GT(r.mirrorPixels, 200u);
        EXPECT_LE(r.falseHits, 0.002) << layers << " layers";
        if (layers > 1) {
            EXPECT_LT(r.unresolved, 0.2) << "the layers see past the shell";
        }
    }
}

/// A mirror sphere beside the edge of a single-sided panel in open space (no room, no floor),
/// the probe at the origin in front of the panel: the sphere's rim sends rays past the panel's
/// edge, where they run behind it, as the probe sees it, for good.
Scene mirrorBesideAPanelInTheOpen() {
    Scene s;
    s.name = "panel-in-the-open";
    s.materials.push_back({.name = "panel", .baseColor = glm::vec4(0.8f, 0.2f, 0.1f, 1.0f)});
    s.materials.push_back({.name = "chrome", .mirror = true});
    Mesh panel = makeQuad(4.0f, 4.0f);
    panel.name = "panel";
    panel.material = 0;
    // makeQuad faces +Y in the XZ plane: stand it up at z = -1, facing the probe.
    panel.worldFromObject = glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, -1.0f)), glm::radians(90.0f),
                                        glm::vec3(1.0f, 0.0f, 0.0f));
    s.meshes.push_back(std::move(panel));
    Mesh sphere = makeUvSphere(0.6f, 64, 32);
    sphere.name = "mirror";
    sphere.material = 1;
    sphere.worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(3.0f, 0.0f, -0.5f));
    s.meshes.push_back(std::move(sphere));
    s.camera = {.position = glm::vec3(6.0f, 0.0f, 3.0f), .target = glm::vec3(3.0f, 0.0f, -0.5f), .fovYDegrees = 20.0f};
    return s;
}

TEST_F(LayersGlTest, ARayBehindEveryLayerLeavesWithTheProbesContents) {
    // One layer holds the panel; a ray that passes its edge gets behind that layer where the
    // probe sees the panel, and the texels alone cannot tell whether it meets something there.
    // The probes hold nothing outside the box around what they baked (padded by a few texel
    // footprints: 0.4 here, the box reaching z = -1.1 - 0.4), so a ray that leaves the box
    // before it gets behind the panel leaves the scene: sky, not unknown, which every one of
    // them was before this rule. A ray that gets behind the panel inside the box stays unknown.
    const Scene scene = mirrorBesideAPanelInTheOpen();
    const RenderOptions o{.width = 96, .height = 96, .probeSize = 128, .method = "cubetrace", .probes = {glm::vec3(0.0f)},
                          .layers = 1, .unresolved = "flag"};
    Renderer renderer(scene, o);
    FrameCapture c;
    renderer.render(nullptr, &c);
    const glm::vec3 sphere(3.0f, 0.0f, -0.5f);
    std::size_t far = 0, farSky = 0, near = 0, nearSky = 0;
    for (const ReflectionRay& ray : reflectionRays(c)) {
        const glm::vec3 d = ray.direction;
        // Rays that graze the tessellated sphere's rim meet it again: not this test's.
        const glm::vec3 oc = ray.origin - sphere;
        const float b = glm::dot(oc, d), disc = b * b - (glm::dot(oc, oc) - 0.61f * 0.61f);
        if (disc > 0.0f && -b + std::sqrt(disc) > 1e-3f && -b - std::sqrt(disc) > -0.1f) continue;
        // Rays that meet the panel (x, y within 2 where z = -1) are not this test's either.
        if (d.z >= 0.0f) continue;
        const glm::vec3 q = ray.origin + ((-1.0f - ray.origin.z) / d.z) * d;
        if (std::abs(q.x) <= 2.0f && std::abs(q.y) <= 2.0f) continue;
        // Where the ray first gets behind the panel as the probe at the origin sees it: past
        // its plane, in a direction through it (|x|, |y| < 2 |z|).
        float zBehind = 0.0f;
        for (float t = 0.0f; t < 40.0f && zBehind == 0.0f; t += 0.005f) {
            const glm::vec3 p = ray.origin + t * d;
            if (p.z < -1.0f && std::abs(p.x) < -2.0f * p.z && std::abs(p.y) < -2.0f * p.z) zBehind = p.z;
        }
        if (zBehind == 0.0f) continue;
        const bool sky = c.hit[ray.pixel].w == float(RayStatus::Sky);
        if (zBehind < -3.0f) {
            ++far;
            farSky += sky;
        } else if (zBehind > -1.2f) {
            ++near;
            nearSky += sky;
        }
    }
    ASSERT_GE(far, 20u) << "the view must send rays behind the panel past the box";
    ASSERT_GE(near, 20u) << "and rays behind it inside the box";
    EXPECT_GE(double(farSky), 0.95 * double(far)) << farSky << " of " << far;
    EXPECT_EQ(nearSky, 0u) << "behind the panel inside the box, something the probe cannot see may be there";
    // And no ray that meets the panel is let out as sky.
    const CompareResult r = compareWithReference(scene, o);
    EXPECT_EQ(r.missedHits, 0.0);
}

}  // namespace
}  // namespace cubetrace
