// The self-test bound (src/methods/self_test_bound.h): which mirrors it covers, that the cells'
// thresholds hold against brute-force ray casts, and that skipping the exact self-test where it
// applies changes no answer while it cuts the bytes a ray reads.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <span>
#include <tuple>

#include <glm/gtc/matrix_transform.hpp>

#include <cubetrace/renderer.h>
#include <cubetrace/scene.h>

#include "methods/method.h"
#include "methods/self_test_bound.h"
#include "passes/gpu_scene.h"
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

TEST(SelfTestBound, CoversConvexAndFlatMirrorsWholeAndTheRestByCells) {
    const SelfTestBound sphere = selfTestBound(oneMesh(makeUvSphere(1.0f, 32, 16)), {0});
    EXPECT_EQ(sphere.kind, SelfTestBound::Kind::Convex);
    // Smooth normals of a 32 x 16 sphere lie within a few degrees of their faces' normals.
    EXPECT_GT(sphere.margin, 0.0f);
    EXPECT_LT(sphere.margin, 0.3f);
    EXPECT_EQ(selfTestBound(oneMesh(makeQuad(2.0f, 1.0f)), {0}).kind, SelfTestBound::Kind::Flat);
    // A torus is not convex: cells, of which the outer half's allow a skip.
    EXPECT_EQ(selfTestBound(oneMesh(makeTorus(1.2f, 0.45f, 24, 12)), {0}).kind, SelfTestBound::Kind::Cells);
    // Turned inside out (normals inward): the mesh lies in front of its faces, a ray leaving
    // it inward meets it again, and from every face it is seen straight up: no cell skips.
    Mesh inward = makeUvSphere(1.0f, 32, 16);
    for (glm::vec3& n : inward.normals) n = -n;
    EXPECT_EQ(selfTestBound(oneMesh(inward), {0}).kind, SelfTestBound::Kind::None);
    // Moved and stretched: still convex (the exhaustive test again: a stretch may magnify
    // relief below its tolerance), with the margin of the new normals.
    Scene moved = oneMesh(makeUvSphere(1.0f, 32, 16));
    moved.meshes[0].worldFromObject = glm::scale(glm::translate(glm::mat4(1.0f), glm::vec3(1, 2, 3)), glm::vec3(3.0f, 1.0f, 1.0f));
    const SelfTestBound again = selfTestBound(moved, {0}, &sphere);
    EXPECT_EQ(again.kind, SelfTestBound::Kind::Convex);
    EXPECT_EQ(again.margin, selfTestBound(moved, {0}).margin);
    EXPECT_NE(again.margin, sphere.margin);
    // A concave mirror shifted keeps its cells, and a point of it maps back to where it was.
    Scene torus = oneMesh(makeTorus(1.2f, 0.45f, 24, 12));
    const SelfTestBound concave = selfTestBound(torus, {0});
    torus.meshes[0].worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(0, 1, 0));
    const SelfTestBound movedCells = selfTestBound(torus, {0}, &concave);
    EXPECT_EQ(movedCells.kind, SelfTestBound::Kind::Cells);
    EXPECT_EQ(movedCells.cells, concave.cells);
    EXPECT_LT(glm::length(glm::vec3(movedCells.cellsFromWorld * glm::vec4(1.2f, 1.0f, 0.0f, 1.0f)) - glm::vec3(1.2f, 0.0f, 0.0f)), 1e-5f);
    // So do small turns and shifts either way, as the viewer drags it: some triangle always
    // comes nearer the origin, and the cells leave room for that.
    for (const float step : {0.01f, 0.1f, 0.4f}) {
        torus.meshes[0].worldFromObject = glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(-step, 0.0f, step)), step, glm::vec3(0.0f, 1.0f, 0.0f));
        const SelfTestBound dragged = selfTestBound(torus, {0}, &concave);
        EXPECT_EQ(dragged.cells, concave.cells) << step;
        EXPECT_NE(dragged.cellsFromWorld, glm::mat4(1.0f)) << step;
    }
    // Two mirrors: one may reflect in the other, so cells.
    Scene two = oneMesh(makeUvSphere(1.0f, 32, 16));
    two.meshes.push_back(makeQuad(2.0f, 1.0f));
    EXPECT_EQ(selfTestBound(two, {0, 1}).kind, SelfTestBound::Kind::Cells);
    EXPECT_EQ(selfTestBound(two, {}).kind, SelfTestBound::Kind::None);
}

/// Möller-Trumbore: t of the ray's hit on the triangle, or -1.
float rayTriangle(glm::vec3 o, glm::vec3 d, glm::vec3 a, glm::vec3 b, glm::vec3 c) {
    const glm::vec3 e1 = b - a, e2 = c - a, q = glm::cross(d, e2);
    const float det = glm::dot(e1, q);
    if (std::abs(det) < 1e-12f) return -1.0f;
    const glm::vec3 s = o - a;
    const float u = glm::dot(s, q) / det;
    const glm::vec3 r = glm::cross(s, e1);
    const float v = glm::dot(d, r) / det;
    if (u < 0.0f || v < 0.0f || u + v > 1.0f) return -1.0f;
    return glm::dot(e2, r) / det;
}

struct CellsCheck {
    std::size_t rays = 0, hits = 0;
};

/// Rays from points inside the mirror triangles (interpolated normal, as the G-buffer has it; at
/// most `origins` triangles, spread over the meshes), in directions the point's cell lets skip
/// the self-test, against every mirror triangle.
CellsCheck castFromTheCells(const Scene& scene, const std::vector<std::size_t>& mirrors, const SelfTestBound& bound, bool nearEdges = false,
                            std::size_t origins = 2048) {
    struct Tri {
        glm::vec3 v[3], n[3];
    };
    std::vector<Tri> tris;
    for (const std::size_t m : mirrors) {
        const std::vector<WorldVertex> w = worldVertices(scene.meshes[m]);
        const std::vector<std::uint32_t>& idx = scene.meshes[m].indices;
        for (std::size_t t = 0; t + 2 < idx.size(); t += 3)
            tris.push_back({{w[idx[t]].position, w[idx[t + 1]].position, w[idx[t + 2]].position},
                            {w[idx[t]].normal, w[idx[t + 1]].normal, w[idx[t + 2]].normal}});
    }
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    CellsCheck out;
    const std::size_t stride = (tris.size() + origins - 1) / origins;  // rays from every stride-th triangle, against all
    for (std::size_t i = 0; i < tris.size(); i += stride) {
        const Tri& t = tris[i];
        // The centre and inside each corner; with nearEdges also near the corners and an edge,
        // where a point of a large triangle lands in the cells it only just enters.
        const glm::vec2 points[] = {glm::vec2(1.0f / 3.0f), glm::vec2(0.1f, 0.1f),     glm::vec2(0.8f, 0.1f),     glm::vec2(0.1f, 0.8f),
                                    glm::vec2(0.005f),      glm::vec2(0.99f, 0.005f), glm::vec2(0.005f, 0.99f), glm::vec2(0.4975f)};
        for (const glm::vec2 bary : std::span<const glm::vec2>(points, nearEdges ? 8 : 4)) {
            const glm::vec3 w(1.0f - bary.x - bary.y, bary.x, bary.y);
            // As the G-buffer has it: rounded off the triangle by up to 8 float steps of the
            // largest coordinate, the ray leaving it along the normal by the shader's offset
            // (shaders/common/rays.glsl).
            const glm::vec3 exact = w.x * t.v[0] + w.y * t.v[1] + w.z * t.v[2];
            const glm::vec3 a = glm::abs(exact);
            const float largest = std::max(a.x, std::max(a.y, a.z));
            const glm::vec3 p = exact + 8.0f * 1.2e-7f * largest * glm::vec3(2.0f * unit(rng) - 1.0f, 2.0f * unit(rng) - 1.0f, 2.0f * unit(rng) - 1.0f);
            const glm::vec3 n = glm::normalize(w.x * t.n[0] + w.y * t.n[1] + w.z * t.n[2]);
            const glm::vec3 origin = p + 1e-4f * std::max(1.0f, largest) * n;
            const float limit = selfTestCellAt(bound, p);
            if (limit >= 1.0f) continue;
            const glm::vec3 s = glm::normalize(glm::cross(n, std::abs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0)));
            const glm::vec3 u = glm::cross(n, s);
            for (int k = 0; k < 16; ++k) {
                // Directions with dot(d, n) just above the limit (the likeliest to meet a
                // mirror) and spread over the rest of the cap.
                const float z = k < 8 ? limit + (1.0f - limit) * 0.002f * float(k + 1) : limit + (1.0f - limit) * unit(rng);
                const float phi = 6.2831853f * unit(rng), r = std::sqrt(std::max(0.0f, 1.0f - z * z));
                const glm::vec3 d = glm::normalize(z * n + r * (std::cos(phi) * s + std::sin(phi) * u));
                ++out.rays;
                for (const Tri& other : tris) {
                    const float h = rayTriangle(origin, d, other.v[0], other.v[1], other.v[2]);
                    if (h > 0.0f) {
                        ++out.hits;
                        break;
                    }
                }
            }
        }
    }
    return out;
}

TEST(SelfTestBound, NoRayACellLetsSkipMeetsAMirror) {
    // A torus (its outer half convex, its inside a saddle), two convex parts side by side, and a
    // bowl-like freeform panel: from points inside every triangle, in directions their cells
    // allow, no ray meets any mirror.
    Scene torus = oneMesh(makeTorus(1.2f, 0.45f, 24, 12));
    Scene pair = oneMesh(makeUvSphere(0.5f, 24, 12));
    pair.meshes.push_back(makeUvSphere(0.4f, 24, 12));
    pair.meshes[1].worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(1.2f, 0.3f, 0.0f));
    Scene panel = oneMesh(makeFreeformPanel({.columns = 24, .rows = 16, .bendX = 0.2f, .bendY = 0.15f}));
    // The torus turned, shrunk uniformly and shifted after its cells were made: they are kept,
    // and hold through the mapping back (SelfTestBound::cellsFromWorld).
    const SelfTestBound torusCells = selfTestBound(torus, {0});
    Scene moved = torus;
    auto turned = [](float scale) {
        return glm::scale(glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(0.5f, -1.0f, 2.0f)), 0.7f, glm::normalize(glm::vec3(1.0f, 2.0f, 0.5f))),
                          glm::vec3(scale));
    };
    moved.meshes[0].worldFromObject = turned(0.75f);
    const SelfTestBound kept = selfTestBound(moved, {0}, &torusCells);
    EXPECT_EQ(kept.cells, torusCells.cells);
    EXPECT_NE(kept.cellsFromWorld, glm::mat4(1.0f));
    // Shifted far out, its points round by more than the pad the cells were made with: made anew
    // (and they hold there).
    Scene far = torus;
    far.meshes[0].worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(1.0e4f, 0.0f, 0.0f));
    const SelfTestBound farCells = selfTestBound(far, {0}, &torusCells);
    ASSERT_EQ(farCells.kind, SelfTestBound::Kind::Cells);
    EXPECT_EQ(farCells.cellsFromWorld, glm::mat4(1.0f));
    EXPECT_EQ(castFromTheCells(far, {0}, farCells).hits, 0u);
    // Made out there and moved back to the origin, its rays leave by a smaller offset than what
    // the cells took for flat allowed: made anew.
    EXPECT_EQ(selfTestBound(torus, {0}, &farCells).cellsFromWorld, glm::mat4(1.0f));
    Scene out = torus;
    out.meshes[0].worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(60.0f, 0.0f, 0.0f));
    const SelfTestBound outCells = selfTestBound(out, {0});
    EXPECT_EQ(selfTestBound(torus, {0}, &outCells).cellsFromWorld, glm::mat4(1.0f));
    EXPECT_NE(selfTestBound(torus, {0}, &outCells).cellsMin, outCells.cellsMin);
    // Enlarged, what the cells took for flat might rise past the ray offset: made anew.
    Scene grown = torus;
    grown.meshes[0].worldFromObject = turned(1.5f);
    EXPECT_EQ(selfTestBound(grown, {0}, &torusCells).cellsFromWorld, glm::mat4(1.0f));
    // Its vertices changed in place, at the same placement: made anew.
    Scene edited = torus;
    for (glm::vec3& v : edited.meshes[0].positions) v.y *= 2.0f;
    EXPECT_NE(selfTestBound(edited, {0}, &torusCells).cellsMin, torusCells.cellsMin);
    // So too past the whole-mesh test's work limit, which keeps no copy of the mesh to compare.
    Scene fine = oneMesh(makeTorus(1.2f, 0.45f, 256, 80));
    ASSERT_GT(double(fine.meshes[0].triangleCount()) * double(fine.meshes[0].positions.size()), kSelfTestBoundMaxWork);
    const SelfTestBound fineCells = selfTestBound(fine, {0});
    ASSERT_EQ(fineCells.kind, SelfTestBound::Kind::Cells);
    for (glm::vec3& v : fine.meshes[0].positions) v.y *= 2.0f;
    EXPECT_NE(selfTestBound(fine, {0}, &fineCells).cellsMin, fineCells.cellsMin);
    // Stretched along one axis the angles change: made anew.
    Scene stretched = torus;
    stretched.meshes[0].worldFromObject = glm::scale(glm::mat4(1.0f), glm::vec3(1.0f, 2.0f, 1.0f));
    EXPECT_EQ(selfTestBound(stretched, {0}, &torusCells).cellsFromWorld, glm::mat4(1.0f));
    for (const auto& [name, scene, previous] : {std::tuple{"torus", &torus, (const SelfTestBound*)nullptr}, std::tuple{"pair", &pair, (const SelfTestBound*)nullptr},
                                                std::tuple{"panel", &panel, (const SelfTestBound*)nullptr}, std::tuple{"moved torus", &moved, &torusCells}}) {
        std::vector<std::size_t> mirrors(scene->meshes.size());
        for (std::size_t i = 0; i < mirrors.size(); ++i) mirrors[i] = i;
        const SelfTestBound bound = selfTestBound(*scene, mirrors, previous);
        ASSERT_EQ(bound.kind, SelfTestBound::Kind::Cells) << name;
        const CellsCheck check = castFromTheCells(*scene, mirrors, bound, true);
        EXPECT_GT(check.rays, 2000u) << name << ": the cells must let a good share of the surface skip";
        EXPECT_EQ(check.hits, 0u) << name << ": " << check.hits << " of " << check.rays << " rays met a mirror";
    }
}

TEST(SelfTestBound, ConcaveCornersAndLargeTrianglesKeepTheirOwnThresholds) {
    // A rippled saddle: in its hollows the triangles around a vertex rise above each other's
    // planes, and a neighbour across a corner once allowed no skip at all (threshold 1); its
    // rise seen from the corner's cone bounds it now. Low-polygon boxes, one tilted: each
    // large triangle's threshold goes to the cells it passes through, not to every cell of its
    // box (where a concave corner's threshold took the whole box's). Brute force as above, and
    // a share of the surface that skips which the old bounds did not reach (the old bounds:
    // saddle 144 of these casts, boxes 672; these: 147456 and 1552).
    Scene saddle = oneMesh(makeFreeformPanel({.width = 2.0f, .height = 2.0f, .columns = 24, .rows = 24, .bendX = 0.0f, .bendY = 0.0f,
                                              .twist = 0.25f, .rippleAmplitude = 0.06f, .rippleWavelength = 0.9f}));
    Scene boxes = oneMesh(makeBox(glm::vec3(0.5f)));
    boxes.meshes.push_back(makeBox(glm::vec3(0.3f, 0.6f, 0.3f)));
    boxes.meshes[1].worldFromObject =
        glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(0.95f, 0.3f, 0.1f)), 0.5f, glm::normalize(glm::vec3(0.3f, 0.2f, 1.0f)));
    for (const auto& [name, scene, least] : {std::tuple{"saddle", &saddle, std::size_t(20000)}, std::tuple{"boxes", &boxes, std::size_t(1200)}}) {
        std::vector<std::size_t> mirrors(scene->meshes.size());
        for (std::size_t i = 0; i < mirrors.size(); ++i) mirrors[i] = i;
        const SelfTestBound bound = selfTestBound(*scene, mirrors);
        ASSERT_EQ(bound.kind, SelfTestBound::Kind::Cells) << name;
        const CellsCheck check = castFromTheCells(*scene, mirrors, bound, true);
        EXPECT_GT(check.rays, least) << name;
        EXPECT_EQ(check.hits, 0u) << name << ": " << check.hits << " of " << check.rays << " rays met a mirror";
    }
}

TEST(SelfTestBound, ASmallCurvedMirrorFarFromTheRestIsNotTakenForFlat) {
    // "On the plane" was 1e-5 of the extent of all the mirrors: a dish 0.4 across with a second
    // mirror 50000 away had its curvature (millimetres) counted as flat, and its cells let rays
    // skip that meet it. Now the tolerance is capped by the ray offset, whatever the extent.
    const Mesh dish = makeFreeformPanel({.width = 0.4f, .height = 0.4f, .columns = 16, .rows = 16, .bendX = -0.5f, .bendY = -0.5f,
                                         .twist = 0.0f, .rippleAmplitude = 0.0f});
    Scene apart = oneMesh(dish);
    apart.meshes.push_back(makeQuad(1.0f, 1.0f));
    apart.meshes[1].worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, -50000.0f));
    const SelfTestBound cells = selfTestBound(apart, {0, 1});
    ASSERT_EQ(cells.kind, SelfTestBound::Kind::Cells);
    const CellsCheck check = castFromTheCells(apart, {0, 1}, cells);
    EXPECT_EQ(check.hits, 0u) << check.hits << " of " << check.rays << " rays met a mirror";
    // The same two parts as one mesh: the whole-mesh test must not find it convex or flat.
    Mesh both = dish;
    const std::uint32_t base = std::uint32_t(both.positions.size());
    const Mesh far = makeQuad(1.0f, 1.0f);
    for (const glm::vec3& v : far.positions) both.positions.push_back(v + glm::vec3(0.0f, 0.0f, -50000.0f));
    both.normals.insert(both.normals.end(), far.normals.begin(), far.normals.end());
    both.uvs.insert(both.uvs.end(), far.uvs.begin(), far.uvs.end());
    for (const std::uint32_t i : far.indices) both.indices.push_back(base + i);
    const SelfTestBound whole = selfTestBound(oneMesh(both), {0});
    EXPECT_NE(whole.kind, SelfTestBound::Kind::Convex);
    EXPECT_NE(whole.kind, SelfTestBound::Kind::Flat);
}

TEST(SelfTestBound, AStretchedMeshIsTestedAnew) {
    // A panel flat but for a ripple of 2e-7 is flat within the tolerance. Stretched 20000 times
    // across its plane the ripple is 4e-3 high: the kind found before must not be kept.
    Scene flat = oneMesh(makeFreeformPanel({.width = 4.0f, .height = 4.0f, .columns = 64, .rows = 64, .bendX = 0.0f, .bendY = 0.0f,
                                            .twist = 0.0f, .rippleAmplitude = 2e-7f, .rippleWavelength = 0.5f}));
    const SelfTestBound before = selfTestBound(flat, {0});
    ASSERT_EQ(before.kind, SelfTestBound::Kind::Flat);
    Scene stretched = flat;
    stretched.meshes[0].worldFromObject = glm::scale(glm::mat4(1.0f), glm::vec3(1.0f, 1.0f, 20000.0f));
    const SelfTestBound after = selfTestBound(stretched, {0}, &before);
    EXPECT_NE(after.kind, SelfTestBound::Kind::Flat);
    if (after.kind == SelfTestBound::Kind::Cells) {
        EXPECT_EQ(castFromTheCells(stretched, {0}, after, false, 512).hits, 0u);
    }
    // Turned and moved instead, it stays flat without a new test.
    Scene turned = flat;
    turned.meshes[0].worldFromObject = glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(1.0f, 2.0f, 3.0f)), 0.5f, glm::vec3(0.0f, 1.0f, 0.0f));
    EXPECT_EQ(selfTestBound(turned, {0}, &before).kind, SelfTestBound::Kind::Flat);
}

class SelfTestBoundGlTest : public test::GlTest, public ::testing::WithParamInterface<std::string> {};

FrameCapture capture(const Scene& scene, RenderOptions o) {
    FrameCapture c;
    Renderer r(scene, o);
    r.render(nullptr, &c);
    return c;
}

// Same colour, hit, status and fetches per mirror pixel in two frames, one with the bound and one
// without; returns the mean bytes per mirror ray of both.
std::pair<double, double> sameAnswers(const FrameCapture& with, const FrameCapture& without) {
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

std::pair<double, double> compareWithAndWithout(const Scene& scene, RenderOptions o) {
    const FrameCapture with = capture(scene, o);
    o.selfTestBound = false;
    return sameAnswers(with, capture(scene, o));
}

TEST_P(SelfTestBoundGlTest, SkippingTheSelfTestChangesNoAnswer) {
    const Scene scene = loadScene(GetParam());
    const int size = GetParam() == "trim" ? 128 : 64;  // trim's chrome is 1.8 % of the image
    const auto [with, without] =
        compareWithAndWithout(scene, {.width = size, .height = size, .probeSize = 64, .method = "cubetrace", .unresolved = "flag"});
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
        // the mirrors' BVH (planar's two-triangle mirror cost one node). Cells skip where
        // nothing of the mirrors rises high above the surface: the torus's outer half and
        // much of its hole (2505 -> 974 bytes a ray at this size; 1579 before the corner
        // cones, 2026-12-22), the panel's front (1655 -> 168), a part of trim's chrome
        // (2355 -> 1889).
        if (mirrors.size() == 1 && scene.meshes[mirrors.front()].triangleCount() > 1000) {
            EXPECT_LT(with, 0.5 * without) << with << " against " << without;
        }
        if (bound.kind == SelfTestBound::Kind::Cells) {
            EXPECT_LT(with, 0.85 * without) << with << " against " << without;  // trim: 0.80
        }
    }
}

INSTANTIATE_TEST_SUITE_P(BuiltinScenes, SelfTestBoundGlTest, ::testing::Values("sphere-room", "torus", "panel", "occluders", "planar", "trim"),
                         [](const auto& info) {
                             std::string name = info.param;
                             for (char& ch : name)
                                 if (ch == '-') ch = '_';
                             return name;
                         });

TEST_F(SelfTestBoundGlTest, AConcaveMirrorMovedKeepsItsAnswers) {
    // The torus turned and shifted after the first frame (the viewer dragging it): its cells are
    // kept and mapped (SelfTestBound::cellsFromWorld), and every answer is the one without the
    // bound, as it was before the move.
    Scene with = loadScene("torus"), without = with;
    const std::size_t torus = [&] {
        for (std::size_t i = 0; i < with.meshes.size(); ++i)
            if (with.isMirror(with.meshes[i])) return i;
        return std::size_t(0);
    }();
    RenderOptions o{.width = 64, .height = 64, .probeSize = 64, .method = "cubetrace", .unresolved = "flag"};
    Renderer a(with, o);
    o.selfTestBound = false;
    Renderer b(without, o);
    a.renderFrame();
    b.renderFrame();
    for (Scene* s : {&with, &without}) {
        glm::mat4& m = s->meshes[torus].worldFromObject;
        m = glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(0.1f, 0.05f, -0.1f)), 0.2f, glm::vec3(0.0f, 1.0f, 0.0f)) * m;
    }
    a.meshesChanged({torus});
    b.meshesChanged({torus});
    FrameCapture ca, cb;
    a.renderFrame(nullptr, &ca);
    b.renderFrame(nullptr, &cb);
    const auto [bytesWith, bytesWithout] = sameAnswers(ca, cb);
    EXPECT_LT(bytesWith, 0.8 * bytesWithout) << "the moved torus's outer half still skips";
}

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
