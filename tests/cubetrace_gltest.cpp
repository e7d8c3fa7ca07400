// Cubemap tracing against the exact reference: watertightness, accuracy thresholds at CI sizes,
// unresolved policies, fragment/compute identity and bounce counting.
#include <gtest/gtest.h>

#include <cubetrace/compare.h>

#include "methods/bvh.h"
#include "methods/method.h"
#include "passes/gbuffer.h"
#include "passes/probes.h"
#include "reference/embree_tracer.h"
#include "reference/rays.h"
#include "scene/builtin_scenes.h"
#include "scene/mesh_builder.h"
#include "testsupport/gl_fixture.h"

namespace cubetrace {
namespace {

class CubetraceGlTest : public test::GlTest {};

/// A mirror sphere in an empty closed cube room: every reflected ray meets a wall the probe at
/// the sphere's centre sees directly.
Scene sphereInEmptyRoom() {
    Scene s;
    s.name = "analytic-room";
    s.materials.push_back({.name = "wall", .baseColor = glm::vec4(0.7f, 0.6f, 0.5f, 1.0f)});
    s.materials.push_back({.name = "chrome", .mirror = true});
    for (Mesh m : makeRoom(glm::vec3(3.0f))) {
        m.material = 0;
        s.meshes.push_back(std::move(m));
    }
    Mesh sphere = makeUvSphere(1.0f, 64, 32);
    sphere.name = "mirror-sphere";
    sphere.material = 1;
    s.meshes.push_back(std::move(sphere));
    s.camera = {.position = {0.5f, 0.8f, 2.6f}, .target = {0.0f, 0.0f, 0.0f}, .fovYDegrees = 50.0f};
    s.probes = {glm::vec3(0.0f)};
    return s;
}

TEST_F(CubetraceGlTest, ClosedRoomIsWatertight) {
    // Every ray must end as a hit on the reconstructed walls: none slips between two texels
    // (seams, face edges, room corners included), none is called unknown.
    const Scene scene = sphereInEmptyRoom();
    for (int probeSize : {32, 64}) {
        const CompareResult r = compareWithReference(
            scene, {.width = 64, .height = 64, .probeSize = probeSize, .method = "cubetrace-dda", .unresolved = "flag"});
        ASSERT_GT(r.mirrorPixels, 500u);
        EXPECT_EQ(r.unresolved, 0.0) << probeSize;
        EXPECT_EQ(r.falseHits, 0.0) << probeSize;
        EXPECT_EQ(r.hitAccuracy, 1.0) << probeSize;
    }
}

TEST_F(CubetraceGlTest, SphereRoomAccuracyAtCiSize) {
    // Issue target at 256² / 512²: >= 0.995 and <= 0.001 false hits (measured 0.999 / 0 there
    // with 4 layers). At 64² with 128² probes each texel spans 4x more and the layers let the
    // probe answer rays behind the boxes too: 2 of 1632 rays meet a box edge thinner than a
    // texel as the probe sees it (0.0012), so false hits are held to 0.002 here.
    const Scene scene = loadScene("sphere-room");
    for (const char* method : {"cubetrace-dda", "cubetrace-linear"}) {
        const CompareResult r = compareWithReference(scene, {.width = 64, .height = 64, .probeSize = 128, .method = method});
        EXPECT_GE(r.hitAccuracy, 0.995) << method;
        EXPECT_LE(r.falseHits, 0.002) << method;
        ASSERT_TRUE(r.fetchesMean.has_value());
        EXPECT_GT(*r.fetchesMean, 1.0);
    }
}

TEST_F(CubetraceGlTest, AutomaticProbesAtALowResolutionAnswerTheRays) {
    // The placement's clearance is counted in texel footprints, 8 times larger at 64² than at
    // 512²: on torus it left one place, squeezed between a sphere and the floor, that with one
    // layer answered no ray at all (every ray unresolved, the image all magenta). With too few
    // places the clearance is relaxed; the probes now answer all but 4.7 % (128x128; 1.9 % with
    // three layers), as at 128² (3.1 %).
    const Scene scene = loadScene("torus");
    const CompareResult r = compareWithReference(
        scene, {.width = 64, .height = 64, .probeSize = 64, .method = "cubetrace", .placement = "auto", .layers = 1, .unresolved = "flag"});
    ASSERT_GT(r.mirrorPixels, 300u);
    EXPECT_LT(r.unresolved, 0.15);
    EXPECT_GT(r.hitAccuracy, 0.8);
}

TEST_F(CubetraceGlTest, EveryProbeUpToTheLimitIsTried) {
    // The walk tried at most 16 probes while the host took up to 254: a 17th was baked and
    // never used. Now the host's limit is the walk's: 20 probes far outside the room, which
    // see only its outside, listed before the one in the room, which answers its rays.
    const Scene scene = sphereInEmptyRoom();
    std::vector<glm::vec3> probes(20, glm::vec3(100.0f, 100.0f, 100.0f));
    for (std::size_t i = 0; i < probes.size(); ++i) probes[i].x += float(i);
    probes.push_back(glm::vec3(0.0f, 1.5f, 0.0f));
    ASSERT_LE(probes.size(), std::size_t(kMaxProbes));
    const CompareResult r = compareWithReference(
        scene, {.width = 32, .height = 32, .probeSize = 16, .method = "cubetrace", .probes = probes, .layers = 1, .unresolved = "flag"});
    ASSERT_GT(r.mirrorPixels, 100u);
    EXPECT_GT(r.hitAccuracy, 0.8);  // 0 when only the first 16 were tried: the far ones answer wrongly
    EXPECT_LT(r.unresolved, 0.2);
}

TEST_F(CubetraceGlTest, OccludersReportUnknownsNotFalseHits) {
    // One single-layer probe at the ellipsoid's centre cannot see behind the pillars: those
    // rays must come back unresolved (flag), not as hits on the pillars; the exact fallback
    // then resolves them. With layers the probe sees behind them: most become answers.
    const Scene scene = loadScene("occluders");
    const RenderOptions flag{.width = 64, .height = 64, .probeSize = 128, .method = "cubetrace-dda",
                             .probes = {builtin::kEllipsoidCenter}, .layers = 1, .unresolved = "flag"};
    const CompareResult r = compareWithReference(scene, flag);
    EXPECT_GT(r.unresolved, 0.01);
    EXPECT_LE(r.falseHits, 0.005);
    RenderOptions layered = flag;
    layered.layers = kDefaultProbeLayers;
    const CompareResult l = compareWithReference(scene, layered);
    EXPECT_LT(l.unresolved, 0.5 * r.unresolved) << l.unresolved << " with layers, " << r.unresolved << " without";
    EXPECT_LE(l.falseHits, 0.005);
    RenderOptions exact = flag;
    exact.unresolved = "exact";
    const CompareResult e = compareWithReference(scene, exact);
    EXPECT_EQ(e.unresolved, 0.0);
    EXPECT_GE(e.hitAccuracy, 0.995);  // 0.999 at 256² / 512² (closing note); one ray is 0.0008 here
}

TEST_F(CubetraceGlTest, UnresolvedPoliciesFillFlagOrTraceExactly) {
    const Scene scene = loadScene("occluders");
    const RenderOptions base{.width = 48, .height = 48, .probeSize = 64, .method = "cubetrace-dda"};
    int magenta[3] = {0, 0, 0};
    const char* policies[3] = {"flag", "envmap", "exact"};
    double unresolved[3];
    for (int k = 0; k < 3; ++k) {
        RenderOptions o = base;
        o.unresolved = policies[k];
        const CompareResult r = compareWithReference(scene, o);
        unresolved[k] = r.unresolved;
        for (std::size_t i = 0; i < r.image.rgba.size(); i += 4)
            magenta[k] += r.image.rgba[i] > 200 && r.image.rgba[i + 1] < 30 && r.image.rgba[i + 2] > 200;
    }
    EXPECT_GT(unresolved[0], 0.0);
    EXPECT_EQ(unresolved[0], unresolved[1]);  // the same rays, filled differently
    EXPECT_EQ(unresolved[2], 0.0);
    EXPECT_GT(magenta[0], 0);  // flag paints (mirror reflectance times) magenta
    EXPECT_EQ(magenta[1], 0);
    EXPECT_EQ(magenta[2], 0);
}

TEST_F(CubetraceGlTest, FragmentAndComputePathsGiveTheSameImage) {
    const Scene scene = loadScene("torus");
    for (const char* method : {"cubetrace-dda", "cubetrace-linear"}) {
        RenderOptions o{.width = 48, .height = 48, .probeSize = 64, .method = method};
        Image fragment, compute;
        {
            Renderer r(scene, o);
            fragment = r.render();
        }
        o.path = "compute";
        {
            Renderer r(scene, o);
            compute = r.render();
        }
        EXPECT_TRUE(fragment.rgba == compute.rgba) << method;
    }
}

TEST_F(CubetraceGlTest, BouncesBetweenFacingMirrorsMatchTheReference) {
    // Two parallel mirrors facing each other in a room: the reference says how many times each
    // ray bounces; the method must report the same count (and the same final hit).
    Scene s;
    s.name = "facing-mirrors";
    s.materials.push_back({.name = "wall", .baseColor = glm::vec4(0.6f, 0.7f, 0.5f, 1.0f)});
    s.materials.push_back({.name = "chrome", .mirror = true, .reflectance = glm::vec3(0.8f)});
    for (Mesh m : makeRoom(glm::vec3(4.0f, 2.5f, 4.0f))) {
        m.material = 0;
        s.meshes.push_back(std::move(m));
    }
    for (float x : {-1.0f, 1.0f}) {
        Mesh q = makeQuad(1.6f, 1.6f);  // XZ plane facing +Y; stand it up facing -+X
        q.name = x < 0 ? "mirror-left" : "mirror-right";
        q.material = 1;
        q.worldFromObject = makeTransform({.translation = {x, 0.0f, 0.0f}, .rotationDegrees = {0.0f, 0.0f, x < 0 ? -90.0f : 90.0f}});
        s.meshes.push_back(std::move(q));
    }
    s.camera = {.position = {0.3f, 0.2f, 0.9f}, .target = {-1.0f, 0.0f, 0.0f}, .fovYDegrees = 40.0f};
    s.probes = {glm::vec3(0.0f, 0.0f, 0.0f)};
    validateScene(s);

    const RenderOptions o{.width = 48, .height = 48, .probeSize = 64, .method = "cubetrace-dda", .bounces = 4};
    FrameCapture capture;
    {
        Renderer r(s, o);
        r.render(nullptr, &capture);
    }
    const std::vector<ReflectionRay> rays = reflectionRays(capture);
    ASSERT_GT(rays.size(), 100u);
    const std::vector<ReferenceHit> ref = ReferenceTracer(s).trace(rays, {.maxBounces = 4});
    std::size_t agree = 0, multi = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
        const RayInfo info = unpackRayInfo(capture.info[rays[i].pixel].y);
        agree += info.bounces == ref[i].bounces && info.status == ref[i].status;
        multi += ref[i].bounces >= 2;
    }
    EXPECT_GT(multi, 40u) << "the view should show repeated reflections";  // 80 of 2160 seen
    EXPECT_GE(double(agree), 0.99 * double(rays.size()));
}

// ---- bytes read per ray ---------------------------------------------------------------------

FrameCapture capture(const Scene& scene, const RenderOptions& options) {
    FrameCapture c;
    Renderer r(scene, options);
    r.render(nullptr, &c);
    return c;
}

TEST_F(CubetraceGlTest, WithoutTheBvhBytesAreTheProbeTexelsFetched) {
    // --self probe --unresolved flag: no BVH is read, so a ray's bytes are its probe fetches
    // times the texel size, on every walk and both paths; the hierarchical walk's hierarchy
    // fetches read a cell twice a texel's size (kProbeHierarchyTexelBytes), and it makes none
    // (a ray that ends in its own texel: with --self probe the walk starts there) to all.
    const Scene scene = loadScene("occluders");
    for (const char* method : {"cubetrace", "cubetrace-dda", "cubetrace-linear"})
        for (const char* path : {"fragment", "compute"}) {
            SCOPED_TRACE(std::string(method) + " " + path);
            const FrameCapture c = capture(scene, {.width = 32, .height = 32, .probeSize = 32, .method = method,
                                                   .self = "probe", .unresolved = "flag", .path = path});
            ASSERT_TRUE(c.countsBytes);
            std::size_t rays = 0;
            for (std::size_t i = 0; i < c.info.size(); ++i) {
                if (c.normal[i].w < 0.5f) continue;
                ++rays;
                ASSERT_GT(c.info[i].x, 0u) << "pixel " << i;
                if (std::string(method) != "cubetrace") {
                    ASSERT_EQ(c.info[i].z, kProbeTexelBytes * c.info[i].x) << "pixel " << i;
                    continue;
                }
                const std::uint32_t extra = kProbeHierarchyTexelBytes - kProbeTexelBytes;
                ASSERT_GE(c.info[i].z, kProbeTexelBytes * c.info[i].x) << "pixel " << i;
                ASSERT_LE(c.info[i].z, kProbeHierarchyTexelBytes * c.info[i].x) << "pixel " << i;
                ASSERT_EQ((c.info[i].z - kProbeTexelBytes * c.info[i].x) % extra, 0u) << "pixel " << i;
            }
            EXPECT_GT(rays, 100u);
        }
}

TEST_F(CubetraceGlTest, SelfTestAndExactFallbackAddTheirBvhBytes) {
    // One single-layer probe cannot see behind the pillars: many rays fall back. The same frame
    // with --unresolved flag stops those rays where the fallback starts and leaves the others
    // as they were, so the fallback's own bytes are the difference. The texel walk: its probe
    // bytes are its fetches times the texel size exactly (the hierarchy's cells are larger).
    const Scene scene = loadScene("occluders");
    RenderOptions exact{.width = 32, .height = 32, .probeSize = 32, .method = "cubetrace-dda",
                        .probes = {builtin::kEllipsoidCenter}, .layers = 1};
    // Every segment tests the mirrors' BVH (the convex ellipsoid would let the first skip it).
    exact.selfTestBound = false;
    RenderOptions flag = exact;
    flag.unresolved = "flag";
    const FrameCapture e = capture(scene, exact), f = capture(scene, flag);
    std::size_t rays = 0, fallbacks = 0;
    for (std::size_t i = 0; i < e.info.size(); ++i) {
        if (e.normal[i].w < 0.5f) continue;
        ++rays;
        const glm::uvec4 a = e.info[i], b = f.info[i];
        const RayInfo info = unpackRayInfo(a.y);
        // --self exact: every segment tests the mirrors' BVH first, at least its root's box.
        const std::uint32_t bvhBytes = a.z - kProbeTexelBytes * a.x;
        ASSERT_GE(a.z, kProbeTexelBytes * a.x) << "pixel " << i;
        EXPECT_GE(bvhBytes, sizeof(BvhNode) * std::uint32_t(info.bounces + 1)) << "pixel " << i;
        EXPECT_EQ(bvhBytes % 16, 0u) << "pixel " << i;
        ASSERT_EQ(a.x, b.x) << "pixel " << i << ": the same probe walk up to the fallback";
        if (!info.fallback) {
            EXPECT_EQ(a.z, b.z) << "pixel " << i;
            continue;
        }
        ++fallbacks;
        // The whole scene's root box at least; a hit adds the root entered, a leaf's triangle
        // tested, and the hit's triangle and attributes read for shading.
        const std::uint32_t least = info.status == RayStatus::Hit
                                        ? 2 * sizeof(BvhNode) + 2 * sizeof(GpuBvhTriangle) + sizeof(GpuBvhAttributes)
                                        : sizeof(BvhNode);
        EXPECT_GE(a.z, b.z + least) << "pixel " << i;
    }
    EXPECT_GT(fallbacks, rays / 50) << fallbacks << " of " << rays << " rays fell back";
}

}  // namespace
}  // namespace cubetrace
