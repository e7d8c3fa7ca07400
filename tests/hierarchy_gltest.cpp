// The min/max distance hierarchy and the hierarchical walk: the pyramid is conservative for the
// texel-plane reconstruction (checked against a brute-force min/max over each texel), and the
// `cubetrace` method gives cubetrace-dda's answers with far fewer fetches.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <optional>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include <cubetrace/compare.h>

#include "methods/method.h"
#include "passes/cube_math.h"
#include "methods/bvh.h"
#include "passes/probe_hierarchy.h"
#include "passes/probe_silhouettes.h"
#include "passes/probes.h"
#include "reference/embree_tracer.h"
#include "scene/builtin_scenes.h"
#include "scene/mesh_builder.h"
#include "testsupport/gl_fixture.h"
#include "testsupport/test_scenes.h"

namespace cubetrace {
namespace {

class HierarchyGlTest : public test::GlTest {};

struct PyramidCounts {
    int deeper = 0, solid = 0, beside = 0, loose = 0;
    int planes = 0;  // level-1 cells with a plane bound
    int covered = 0, coverWrong = 0;  // the silhouette pass's sub-samples
    int hidden = 0, hiddenWrong = 0;  // and the surfaces they met off the neighbours' planes
};

constexpr glm::ivec2 kBesideSteps[4] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};  // besideStep(k)

/// Sub-sample (row, col) from the edge toward neighbour q, as (a, b) (coverBit in probe_texel.glsl).
glm::ivec2 coverSample(glm::ivec2 q, int row, int col) {
    return {q.x > 0 ? 3 - row : q.x < 0 ? row : col, q.y > 0 ? 3 - row : q.y < 0 ? row : col};
}

/// The silhouette pass's sub-samples of layer 0 against Embree: per empty texel beside a
/// surface, each sub-sample of the half toward each flagged neighbour is covered where an exact
/// ray from C, mirrors passed over (the probe leaves them out), meets a surface within 2 %
/// (PROBE_CONTINUITY) of a flagged neighbour's plane depth along it; and the texel's hidden
/// depth is the least distance, over those sub-samples, of the first surface such a ray meets
/// from just before the nearest plane to twice the farthest (HIDDEN_REACH) where that surface
/// lies on no such plane, rounded down to 1/32.
void checkSilhouettes(const Scene& scene, const ProbeSet& probes, glm::vec3 center, PyramidCounts& counts) {
    const ReferenceTracer tracer(scene);
    const int size = probes.size;
    const float tolerance = 0.02f, reachFactor = 2.0f;
    for (int face = 0; face < 6; ++face) {
        const std::vector<ProbeTexel> texels = ProbeBakePass::readSurface(probes, 0, face, 0);
        const auto texelDir = [&](float u, float v) { return glm::normalize(cubeFaceDirection(face, u / size, v / size)); };
        // The distance of the first surface other than a mirror along w from C between
        // distances `from` and `to`; +inf where there is none.
        const auto firstSurface = [&](glm::vec3 w, float from, float to) {
            glm::vec3 origin = center + from * w;
            SurfaceHit hit;
            while (tracer.intersect(origin, w, hit)) {
                const float distance = glm::length(hit.position - center);
                if (distance > to) break;
                if (!scene.isMirror(scene.meshes[hit.mesh])) return distance;
                origin = hit.position + 1e-4f * w;
            }
            return INFINITY;
        };
        for (int j = 0; j < size; ++j)
            for (int i = 0; i < size; ++i) {
                const ProbeTexel& t = texels[std::size_t(j * size + i)];
                if (!std::isinf(t.distance) || t.beside == 0) continue;
                std::uint32_t wanted = 0;
                for (int q = 0; q < 4; ++q)
                    for (int r = 0; r < 8 && (t.beside >> q & 1u); ++r) {
                        const glm::ivec2 ab = coverSample(kBesideSteps[q], r / 4, r % 4);
                        wanted |= 1u << (ab.x + 4 * ab.y);
                    }
                std::uint32_t cover = 0;
                float hidden = INFINITY;
                for (int sample = 0; sample < 16; ++sample) {
                    if (!(wanted >> sample & 1u)) continue;
                    const glm::vec3 w = texelDir(i + (sample % 4 + 0.5f) / 4.0f, j + (sample / 4 + 0.5f) / 4.0f);
                    std::vector<float> depths;  // every flagged neighbour's plane along w
                    for (int k = 0; k < 4; ++k) {
                        if (!(t.beside >> k & 1u)) continue;
                        const glm::ivec2 n = glm::ivec2(i, j) + kBesideSteps[k];
                        const ProbeTexel& nb = texels[std::size_t(n.y * size + n.x)];
                        const glm::vec3 p = texelDir(n.x + 0.5f, n.y + 0.5f) * nb.distance;
                        const float den = glm::dot(w, nb.normal), num = glm::dot(p, nb.normal);
                        if (den < 0.0f && num < 0.0f) depths.push_back(num / den);
                    }
                    if (depths.empty()) continue;
                    const float from = *std::min_element(depths.begin(), depths.end()) * (1.0f - tolerance);
                    const float first = firstSurface(w, from, reachFactor * *std::max_element(depths.begin(), depths.end()));
                    bool onPlane = false;
                    for (float depth : depths) {
                        onPlane = onPlane || std::abs(first - depth) <= tolerance * depth;
                        if (std::isfinite(firstSurface(w, depth * (1.0f - tolerance), depth * (1.0f + tolerance))))
                            cover |= 1u << sample;
                    }
                    if (!onPlane) hidden = std::min(hidden, first);
                }
                counts.coverWrong += t.cover != cover;
                counts.covered += std::popcount(t.cover);
                // Rounded down to 1/32, within a little of float rounding either way.
                const bool hiddenRight = std::isinf(hidden) ? std::isinf(t.hidden)
                                                            : t.hidden <= hidden * 1.0001f && t.hidden >= hidden * (1.0f - 1.0f / 32.0f - 1e-4f);
                counts.hiddenWrong += !hiddenRight;
                counts.hidden += std::isfinite(t.hidden);
            }
    }
}

/// Every cell above level 1 holds the min and max of its four children, flagged solid when any
/// is, and their one plane where they all have it (or no surface), with the least offset; up to
/// one cell for the face.
void checkReduction(const ProbeSet& probes, int face, int layer) {
    std::vector<HierarchyCell> child = ProbeHierarchyPass::readCells(probes, 0, face, 1, layer);
    for (int level = 2; (probes.size >> level) >= 1; ++level) {
        const std::vector<HierarchyCell> coarse = ProbeHierarchyPass::readCells(probes, 0, face, level, layer);
        const int cs = probes.size >> level, fs = cs * 2;
        for (int j = 0; j < cs; ++j)
            for (int i = 0; i < cs; ++i) {
                const HierarchyCell* cells[4] = {&child[std::size_t(2 * j * fs + 2 * i)], &child[std::size_t(2 * j * fs + 2 * i + 1)],
                                                 &child[std::size_t((2 * j + 1) * fs + 2 * i)], &child[std::size_t((2 * j + 1) * fs + 2 * i + 1)]};
                glm::vec2 c[4];
                for (int q = 0; q < 4; ++q) c[q] = cells[q]->minMax;
                const HierarchyCell& cell = coarse[std::size_t(j * cs + i)];
                const glm::vec2 got = cell.minMax;
                EXPECT_EQ(got.x, std::min(std::min(c[0].x, c[1].x), std::min(c[2].x, c[3].x))) << probes.size << "² level " << level;
                EXPECT_EQ(std::abs(got.y), std::max(std::max(std::abs(c[0].y), std::abs(c[1].y)), std::max(std::abs(c[2].y), std::abs(c[3].y))))
                    << probes.size << "² level " << level;
                EXPECT_EQ(got.y < 0.0f, c[0].y < 0.0f || c[1].y < 0.0f || c[2].y < 0.0f || c[3].y < 0.0f) << probes.size << "² level " << level;
                // The plane: the children's one key (those with no surface aside), else none.
                std::uint32_t key = HierarchyCell::kPlaneAny;
                float offset = INFINITY;
                for (const HierarchyCell* k : cells) {
                    if (k->planeKey == HierarchyCell::kPlaneAny) continue;
                    key = key == HierarchyCell::kPlaneAny || key == k->planeKey ? k->planeKey : HierarchyCell::kPlaneNone;
                    offset = std::min(offset, k->planeOffset);
                }
                EXPECT_EQ(cell.planeKey, key) << probes.size << "² level " << level << " cell " << i << "," << j;
                if ((key & 1u) != 0u) {
                    EXPECT_EQ(cell.planeOffset, offset) << probes.size << "² level " << level << " cell " << i << "," << j;
                }
            }
        child = coarse;
    }
    EXPECT_EQ(child.size(), 1u) << "the atlas ends at one cell per face";
}

/// Builds one 128² probe at `center` with 3 layers and checks its pyramid against brute force.
void checkPyramid(const Scene& scene, glm::vec3 center, PyramidCounts& counts) {
    const int size = 128, layers = 3;
    GpuScene gpu(scene);
    const gl::ShaderSources shaders;
    ProbeBakePass bake(shaders);
    ProbeSet probes = bake.makeTarget(scene, makeProbes(scene, {center}, true), size, layers);
    bake.run(gpu, probes);
    const GpuBvh bvh(scene, gatherTriangles(scene), "test bvh");
    gl::Buffer probeInfo;
    uploadProbeInfo(probes, probeInfo);
    ProbeSilhouettePass(shaders).run(gpu, bvh, probeInfo, true, probes);
    ProbeHierarchyPass hierarchy(shaders);
    hierarchy.run(probes);
    checkSilhouettes(scene, probes, center, counts);
    int& deeper = counts.deeper;
    int& solid = counts.solid;
    int& beside = counts.beside;
    int& loose = counts.loose;
    std::array<std::vector<glm::vec2>, 6> previous;  // per face, the previous layer's texel bounds
    for (int layer = 0; layer < layers; ++layer)
        for (int face = 0; face < 6; ++face) {
            const std::vector<ProbeTexel> texels = ProbeBakePass::readSurface(probes, 0, face, layer);
            const std::vector<ProbeTexel> nearer =
                layer > 0 ? ProbeBakePass::readSurface(probes, 0, face, layer - 1) : std::vector<ProbeTexel>{};
            // Level 0 by brute force, as the walk's finest test reconstructs each texel: the
            // plane's depth (+inf where a direction misses it) over a 9 x 9 grid of directions
            // covering the texel, edges included. An empty texel: (+inf, +inf), but on layer 0
            // where a neighbour in the face holds a surface, the least depth of those
            // neighbours' planes over the half of the texel toward each (where the walk's
            // besideSurface rule tests them), and the silhouette pass's flags.
            const auto planeDepths = [&](int pi, int pj, int ci, int cj) {
                const ProbeTexel& t = texels[std::size_t(pj * size + pi)];
                const glm::vec3 s = glm::normalize(cubeFaceDirection(face, (pi + 0.5f) / size, (pj + 0.5f) / size)) * t.distance;
                const float num = glm::dot(s, t.normal);
                // The part of texel c the plane counts over: all of it for its own, else the half toward p.
                const glm::vec2 from(pi > ci ? 0.5f : 0.0f, pj > cj ? 0.5f : 0.0f), to(pi < ci ? 0.5f : 1.0f, pj < cj ? 0.5f : 1.0f);
                float mn = INFINITY, mx = 0.0f;
                for (int b = 0; b <= 8; ++b)
                    for (int a = 0; a <= 8; ++a) {
                        const glm::vec2 uv = from + (to - from) * glm::vec2(a / 8.0f, b / 8.0f);
                        const glm::vec3 w = glm::normalize(cubeFaceDirection(face, (ci + uv.x) / size, (cj + uv.y) / size));
                        const float den = glm::dot(w, t.normal);
                        const float depth = den < 0.0f && num < 0.0f ? num / den : INFINITY;
                        mn = std::min(mn, depth);
                        mx = std::max(mx, depth);
                    }
                return glm::vec2(mn, mx);
            };
            std::vector<glm::vec2> finer(std::size_t(size * size));
            std::vector<bool> solidTexel(finer.size()), besideTexel(finer.size());
            for (int j = 0; j < size; ++j)
                for (int i = 0; i < size; ++i) {
                    const std::size_t k = std::size_t(j * size + i);
                    const ProbeTexel& t = texels[k];
                    if (std::isinf(t.distance)) {
                        finer[k] = glm::vec2(INFINITY);
                        std::uint32_t flags = 0;
                        for (int q = 0; q < 4; ++q) {
                            const glm::ivec2 n = glm::ivec2(i, j) + kBesideSteps[q];
                            if (layer > 0 || n.x < 0 || n.y < 0 || n.x >= size || n.y >= size) continue;
                            if (std::isinf(texels[std::size_t(n.y * size + n.x)].distance)) continue;
                            flags |= 1u << q;
                            finer[k].x = std::min(finer[k].x, planeDepths(n.x, n.y, i, j).x);
                        }
                        // The silhouette pass stored the least of those planes' depths in the
                        // texel, rounded down (probeBesideCode): below the brute-force minimum,
                        // and the closed-form bound within 2 % of it nearly everywhere.
                        if (flags != 0) {
                            EXPECT_LE(t.besideDepth, finer[k].x * (1.0f + 1e-5f)) << "the stored beside depth, " << face << " " << i << "," << j;
                            loose += t.besideDepth < 0.98f * finer[k].x;
                        } else {
                            EXPECT_TRUE(std::isinf(t.besideDepth)) << face << " " << i << "," << j;
                        }
                        // And the distance of a surface its sub-samples met off those planes
                        // (checked against Embree by checkSilhouettes): the walk's hidden rule.
                        finer[k].x = std::min(finer[k].x, t.hidden);
                        besideTexel[k] = flags != 0;
                        beside += besideTexel[k];
                        EXPECT_EQ(t.beside, flags) << "the silhouette pass's flags, " << layer << " " << face << " " << i << "," << j;
                        continue;
                    }
                    deeper += layer > 0;
                    // The solid flag: a back face right behind a front face.
                    solidTexel[k] = layer > 0 && t.backFacing && !std::isinf(nearer[k].distance) && !nearer[k].backFacing;
                    solid += solidTexel[k];
                    EXPECT_EQ(t.solidInFront, solidTexel[k]) << "the bake's flag, " << layer << " " << face << " " << i << "," << j;
                    finer[k] = planeDepths(i, j, i, j);
                }
            // Level 1 holds, per 2 x 2 texels, what the walk in interval `layer` asks: a range
            // from below this layer's minimum to above the previous layer's maximum (0 for layer
            // 0), conservative and still useful: the closed-form bound loses a little against
            // the exact minimum.
            const std::vector<HierarchyCell> level1 = ProbeHierarchyPass::readCells(probes, 0, face, 1, layer);
            const int s1 = size / 2;
            for (int j = 0; j < s1; ++j)
                for (int i = 0; i < s1; ++i) {
                    float mn = INFINITY, mxPrevious = 0.0f;
                    bool anySolid = false, anySurface = false, anyBeside = false, oneNormal = true;
                    std::optional<glm::vec3> normal;
                    // Of the texels' planes along their normal, in double: the least, and the least
                    // less 5e-6 of the texel's distance from C (half the shader's rounding margin).
                    double leastOffset = INFINITY, leastBound = INFINITY, farthest = 0.0;
                    for (int q = 0; q < 4; ++q) {
                        const std::size_t k = std::size_t((2 * j + q / 2) * size + 2 * i + q % 2);
                        mn = std::min(mn, finer[k].x);
                        if (layer > 0) mxPrevious = std::max(mxPrevious, previous[std::size_t(face)][k].y);
                        anySolid = anySolid || solidTexel[k];
                        anySurface = anySurface || !std::isinf(texels[k].distance) || besideTexel[k];
                        anyBeside = anyBeside || besideTexel[k];
                        const ProbeTexel& t = texels[k];
                        if (std::isinf(t.distance)) continue;
                        // The same packed normal: the same decoded one, bit for bit.
                        oneNormal = oneNormal && (!normal || std::memcmp(&*normal, &t.normal, sizeof(glm::vec3)) == 0);
                        normal = t.normal;
                        // The plane the finest test reconstructs (fetchLayer): the texel's centre
                        // direction at its distance, its normal facing C.
                        const glm::dvec3 w = glm::normalize(glm::dvec3(cubeFaceDirection(face, (2 * i + q % 2 + 0.5f) / size, (2 * j + q / 2 + 0.5f) / size)));
                        const double offset = -glm::dot(w * double(t.distance), glm::dvec3(t.normal));
                        leastOffset = std::min(leastOffset, offset);
                        leastBound = std::min(leastBound, offset - 5e-6 * double(t.distance));
                        farthest = std::max(farthest, double(t.distance));
                    }
                    const HierarchyCell& cell = level1[std::size_t(j * s1 + i)];
                    const glm::vec2 got = cell.minMax;
                    // The plane bound: where every surface in the cell has one normal (a flat
                    // wall), every point in front of the least offset along it is in front of
                    // them all; below the least by a little (1e-5 of the distance from C, which
                    // float rounding stays far below), never above. Empty texels beside a
                    // surface (the walk's besideSurface and hidden rules) allow none.
                    if (!anySurface) {
                        EXPECT_EQ(cell.planeKey, HierarchyCell::kPlaneAny) << layer << " " << face << " " << i << "," << j;
                    } else if (anyBeside || !oneNormal || !normal || leastOffset <= 0.0) {
                        EXPECT_EQ(cell.planeKey, HierarchyCell::kPlaneNone) << layer << " " << face << " " << i << "," << j;
                    } else if (leastOffset <= 2e-5 * farthest) {
                        // A plane nearly through C (seen edge-on): either way within rounding.
                        EXPECT_TRUE(cell.planeKey == HierarchyCell::kPlaneNone || double(cell.planeOffset) <= leastBound);
                    } else {
                        ++counts.planes;
                        EXPECT_EQ(cell.planeKey & 1u, 1u) << "one normal, so one plane: " << layer << " " << face << " " << i << "," << j;
                        const glm::vec3 keyNormal = unpackProbeNormal(cell.planeKey);
                        EXPECT_EQ(std::memcmp(&keyNormal, &*normal, sizeof(glm::vec3)), 0) << "the texels' normal, " << layer << " " << face << " " << i << "," << j;
                        EXPECT_LE(double(cell.planeOffset), leastBound) << layer << " " << face << " " << i << "," << j;
                        EXPECT_GE(double(cell.planeOffset), leastOffset - 2e-5 * farthest) << layer << " " << face << " " << i << "," << j;
                    }
                    EXPECT_EQ(got.y < 0.0f, anySolid) << layer << " " << face << " " << i << "," << j;
                    if (layer == 0) {
                        EXPECT_EQ(got.y, 0.0f) << "no layer before layer 0, " << face << " " << i << "," << j;
                    }
                    EXPECT_GE(std::abs(got.y), std::min(mxPrevious, 3e38f) * (1.0f - 1e-5f)) << layer << " " << face << " " << i << "," << j;
                    if (!anySurface) {
                        // T_INF (3e38) in the shader: never below any distance.
                        EXPECT_GE(got.x, 3e38f) << "an empty cell must not lower a minimum";
                        continue;
                    }
                    EXPECT_LE(got.x, mn * (1.0f + 1e-5f)) << layer << " " << face << " " << i << "," << j;
                    loose += got.x < 0.98f * mn;
                }
            checkReduction(probes, face, layer);
            previous[std::size_t(face)] = std::move(finer);
        }
}

TEST_F(HierarchyGlTest, PyramidBoundsTheReconstructedSurfaceOnEveryLayer) {
    // occluders: boxes in a room, so layers 1 and 2 hold back faces and walls behind them; the
    // probe at the ellipsoid mirror's centre sees every pillar, face on and from behind. torus:
    // open to the sky, so layer 0 has empty texels beside the floor's and the objects' edges;
    // the probe in the ring's hole. At 128² a slice takes 2 x 2 workgroups, so level 7 comes
    // from the last of them to finish (shaders/probe_hierarchy.comp.glsl).
    PyramidCounts occluders, torus;
    checkPyramid(loadScene("occluders"), builtin::kEllipsoidCenter, occluders);
    checkPyramid(loadScene("torus"), builtin::kTorusCenter, torus);
    // The scenes exercise the deeper layers, the solid flag and the empty texels beside a surface at all.
    EXPECT_GT(occluders.deeper, 1000);
    EXPECT_GT(occluders.solid, 100);
    EXPECT_GT(torus.beside, 200) << "empty texels beside a surface on layer 0";
    // The room's walls and the pillars' faces are flat: plane bounds on every layer.
    EXPECT_GT(occluders.planes, 10000) << "level-1 cells with a plane bound";
    // Their sub-samples as Embree sees them (measured: none differ, of 1544 texels; GPU and CPU
    // traversals may split a ray that grazes an edge differently), with covered sub-samples
    // where an edge reaches past the rasterized texel (occluders: 1132; the torus floor's far
    // edge happens to lie on the surface side of its texels' boundary all along: all free).
    EXPECT_LE(occluders.coverWrong + torus.coverWrong, (occluders.beside + torus.beside) / 100)
        << "texels whose sub-samples differ from Embree's";
    EXPECT_GT(occluders.covered, occluders.beside / 2) << "covered sub-samples";
    // Neither has a surface the texel centres miss beside an edge; the plate seen edge-on past
    // a panel's edge does (test_scenes.h), and its sub-samples find it as Embree does.
    PyramidCounts plate;
    checkPyramid(test::plateBesideAnEdge(), glm::vec3(0.0f), plate);
    // (measured: 36 of the plate's 372 flagged texels, none differing from Embree).
    EXPECT_EQ(occluders.hidden + torus.hidden, 0);
    EXPECT_GT(plate.hidden, 0) << "texels where a sub-sample met the plate";
    EXPECT_LE(occluders.hiddenWrong + torus.hiddenWrong + plate.hiddenWrong, (occluders.beside + torus.beside + plate.beside) / 100)
        << "texels whose hidden depth differs from Embree's";
    // At 128² the closed-form bound is within 2 % of the exact minimum nearly everywhere.
    EXPECT_LE(occluders.loose + torus.loose, 20) << "level-1 minima more than 2 % below the exact one";
}

TEST_F(HierarchyGlTest, EveryProbeSizeGetsItsWholePyramid) {
    // The dispatch changes shape with the size (shaders/probe_hierarchy.comp.glsl): one cell
    // at 2² and 4², one invocation's 8 x 8 texels at 8², shared memory up to 64², the last
    // workgroup of a face above. At every size each level-1 cell of layer 1 holds layer 0's
    // distances below its max and its own above its min, and the reduction goes up to one cell.
    const Scene scene = loadScene("torus");
    GpuScene gpu(scene);
    const gl::ShaderSources shaders;
    ProbeBakePass bake(shaders);
    ProbeHierarchyPass hierarchy(shaders);
    const GpuBvh bvh(scene, gatherTriangles(scene), "test bvh");
    for (int size = 2; size <= 256; size *= 2) {
        ProbeSet probes = bake.makeTarget(scene, makeProbes(scene, {builtin::kTorusCenter}, true), size, 2);
        bake.run(gpu, probes);
        gl::Buffer probeInfo;
        uploadProbeInfo(probes, probeInfo);
        ProbeSilhouettePass(shaders).run(gpu, bvh, probeInfo, true, probes);
        hierarchy.run(probes);
        int surfaces = 0;
        for (int face = 0; face < 6; ++face) {
            const std::vector<ProbeTexel> first = ProbeBakePass::readSurface(probes, 0, face, 0);
            const std::vector<ProbeTexel> second = ProbeBakePass::readSurface(probes, 0, face, 1);
            const std::vector<glm::vec2> level1[2] = {ProbeHierarchyPass::read(probes, 0, face, 1, 0),
                                                      ProbeHierarchyPass::read(probes, 0, face, 1, 1)};
            for (int j = 0; j < size; ++j)
                for (int i = 0; i < size; ++i) {
                    const std::size_t k = std::size_t(j * size + i), c = std::size_t((j / 2) * (size / 2) + i / 2);
                    // Layer j's min below its texels, layer j - 1's max above the previous layer's.
                    if (!std::isinf(first[k].distance)) {
                        ++surfaces;
                        EXPECT_LE(level1[0][c].x, first[k].distance * (1.0f + 1e-5f)) << size << "² face " << face << " texel " << i << "," << j;
                        EXPECT_GE(std::abs(level1[1][c].y), first[k].distance * (1.0f - 1e-5f)) << size << "² face " << face << " texel " << i << "," << j;
                    }
                    if (!std::isinf(second[k].distance)) {
                        EXPECT_LE(level1[1][c].x, second[k].distance * (1.0f + 1e-5f)) << size << "² face " << face << " texel " << i << "," << j;
                    }
                }
            for (int layer = 0; layer < 2; ++layer) checkReduction(probes, face, layer);
        }
        EXPECT_GT(surfaces, size * size) << size << "²: the torus probe sees more than one face's worth of surface";
    }
}

FrameCapture capture(const Scene& scene, RenderOptions o) {
    FrameCapture c;
    Renderer r(scene, o);
    r.render(nullptr, &c);
    return c;
}

/// The hierarchical walk (o.method "cubetrace") against cubetrace-dda on the same rays: how many
/// answers agree (status, bounces, layer, and a hit within 0.1 % of the ray's length), how many
/// are hits, and the fetches of each.
struct WalkComparison {
    std::size_t rays = 0, same = 0, hits = 0;
    double fetches = 0.0, ddaFetches = 0.0;
};
WalkComparison compareWithTheTexelWalk(const Scene& scene, RenderOptions o) {
    const FrameCapture hier = capture(scene, o);
    o.method = "cubetrace-dda";
    const FrameCapture dda = capture(scene, o);
    WalkComparison w;
    for (std::size_t i = 0; i < hier.normal.size(); ++i) {
        if (hier.normal[i].w < 0.5f) continue;
        ++w.rays;
        const RayInfo a = unpackRayInfo(hier.info[i].y), b = unpackRayInfo(dda.info[i].y);
        const float length = glm::length(glm::vec3(dda.hit[i]) - glm::vec3(dda.position[i]));
        const bool hitAgrees = a.status != RayStatus::Hit || glm::length(glm::vec3(hier.hit[i]) - glm::vec3(dda.hit[i])) <= 1e-3f * length;
        w.same += a.status == b.status && a.bounces == b.bounces && a.layer == b.layer && hitAgrees;
        w.hits += a.status == RayStatus::Hit;
        w.fetches += hier.info[i].x;
        w.ddaFetches += dda.info[i].x;
    }
    return w;
}

class HierarchyEquivalenceGlTest : public test::GlTest, public ::testing::WithParamInterface<std::string> {};

TEST_P(HierarchyEquivalenceGlTest, SameAnswersAsTheTexelWalkWithFewerFetches) {
    // Raw probe answers (unresolved flagged, not traced exactly) of both walks on the same rays,
    // with the default depth layers: same status, layer and hit (within 0.1 % of the ray
    // length) on >= 99.9 % of them.
    const WalkComparison w = compareWithTheTexelWalk(
        loadScene(GetParam()), {.width = 48, .height = 48, .probeSize = 128, .method = "cubetrace", .unresolved = "flag"});
    ASSERT_GT(w.rays, 100u);
    EXPECT_GE(double(w.same), 0.999 * double(w.rays)) << w.same << " of " << w.rays;
    // Device-independent cost: at 128² probes the texel walk needs several times more fetches
    // (about 25x measured on sphere-room); the hierarchy's mean stays a few dozen, also where a
    // ray tries several of the automatic probes (planar: 56 here, 128² texels being 4x coarser
    // than the default's, so more rays meet silhouettes and go on to the next probe).
    EXPECT_LE(w.fetches / double(w.rays), 64.0);
    EXPECT_GE(w.ddaFetches / w.fetches, 3.0);
}

TEST_F(HierarchyGlTest, WithSelfProbeTheWalksAgreeOnTheRaysOwnTexel) {
    // --self probe: the texel the ray leaves its mirror in decides, by the ray's direction,
    // which side of the mirror's own plane it is on (originG). The hierarchical walk started at
    // the top level and could skip or enter that texel as a cell before walking it, on the
    // other side of the plane than the texel walk (panel, 32² probes, one layer: 34 rays).
    const WalkComparison w = compareWithTheTexelWalk(
        loadScene("panel"), {.width = 96, .height = 96, .probeSize = 32, .method = "cubetrace", .layers = 1, .self = "probe", .unresolved = "flag"});
    ASSERT_GT(w.rays, 1000u);
    EXPECT_EQ(w.same, w.rays);
}

TEST_F(HierarchyGlTest, ARayGrazingAFlatFloorSkipsItThroughThePlaneBound) {
    // A mirror standing on a wide floor, leaning back 3 degrees, the camera in front of it: the
    // reflected rays come back low over the floor and slowly down to it, to meet it metres off
    // at a few degrees or leave for the sky. Seen from the probe above the floor, such a ray's distance from C
    // stays within a little of the floor's depth in the ray's direction, so no cell coarser
    // than a few texels clears it by the distance bounds alone; the floor's plane bound does.
    Scene scene;
    scene.name = "grazing floor";
    scene.materials = {{.name = "floor", .baseColor = glm::vec4(0.6f, 0.6f, 0.6f, 1.0f)}, {.name = "chrome", .mirror = true}};
    Mesh floor = makeQuad(60.0f, 60.0f);  // faces +Y
    floor.name = "floor";
    floor.material = 0;
    Mesh mirror = makeQuad(2.0f, 1.0f);
    mirror.name = "mirror";
    mirror.material = 1;
    mirror.worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.55f, -1.0f)) *
                             glm::rotate(glm::mat4(1.0f), glm::radians(93.0f), glm::vec3(1, 0, 0));
    scene.meshes = {std::move(floor), std::move(mirror)};
    scene.camera = {.position = glm::vec3(0.0f, 0.4f, 3.0f), .target = glm::vec3(0.0f, 0.4f, -1.0f), .fovYDegrees = 30.0f};
    const WalkComparison w = compareWithTheTexelWalk(scene, {.width = 48, .height = 48, .probeSize = 128, .method = "cubetrace",
                                                             .probes = {glm::vec3(0.0f, 0.3f, 0.0f)}, .unresolved = "flag"});
    ASSERT_GT(w.rays, 500u);
    EXPECT_GT(w.hits, w.rays / 4) << "rays that meet the floor";
    EXPECT_GE(double(w.same), 0.999 * double(w.rays)) << w.same << " of " << w.rays << " as the texel walk";
    // Measured: 16.5 fetches a ray; 24.2 with the walk's plane test left out (the same answers).
    EXPECT_LE(w.fetches / double(w.rays), 20.0) << "fetches a ray";
}

INSTANTIATE_TEST_SUITE_P(BuiltinScenes, HierarchyEquivalenceGlTest,
                         ::testing::Values("sphere-room", "torus", "panel", "occluders", "planar", "dense"),
                         [](const auto& info) {
                             std::string name = info.param;
                             for (char& ch : name)
                                 if (ch == '-') ch = '_';
                             return name;
                         });

}  // namespace
}  // namespace cubetrace
