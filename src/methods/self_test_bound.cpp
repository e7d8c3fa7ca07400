#include "methods/self_test_bound.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <thread>
#include <unordered_map>

#include "methods/bvh.h"
#include "passes/gpu_scene.h"

namespace cubetrace {
namespace {

/// One mirror triangle as the cells see it: corners, vertex ids (equal positions share one),
/// the face normal oriented like its vertex normals, and the largest chord to those.
struct CellTriangle {
    glm::vec3 v[3];
    std::uint32_t id[3];
    glm::vec3 normal;
    float margin = 0.0f;
    glm::vec3 lo, hi;
    bool degenerate = false;
};

/// A triangle's unit face normal, oriented like its vertex normals, and the largest chord
/// between it and them (how far the G-buffer's interpolated normal may stray from it); false for
/// a degenerate triangle (no plane, no pixel of its own).
bool orientedFace(const WorldVertex& a, const WorldVertex& b, const WorldVertex& c, glm::vec3& normal, float& chord) {
    glm::vec3 f = glm::cross(b.position - a.position, c.position - a.position);
    const float area2 = glm::length(f);
    if (!(area2 > 0.0f)) return false;
    f /= area2;
    if (glm::dot(f, a.normal + b.normal + c.normal) < 0.0f) f = -f;
    normal = f;
    chord = std::max(glm::length(a.normal - f), std::max(glm::length(b.normal - f), glm::length(c.normal - f)));
    return true;
}

/// The largest |p|inf of a point in the box [lo, hi].
float largestMagnitude(glm::vec3 lo, glm::vec3 hi) {
    const glm::vec3 far = glm::max(glm::abs(lo), glm::abs(hi));
    return std::max(far.x, std::max(far.y, far.z));
}

/// The least max(1, |p|inf) of a point in the box [lo, hi]: what its least ray offset is 1e-4 of.
float leastMagnitude(glm::vec3 lo, glm::vec3 hi) {
    const glm::vec3 away = glm::max(glm::vec3(0.0f), glm::max(lo, -hi));  // nearest point of the box to 0, per axis
    return std::max(1.0f, std::max(away.x, std::max(away.y, away.z)));
}

/// The largest height above a face that may count as "on its plane": float rounding of the
/// corners, 1e-5 of the extent the test looks at, but never more than 0.4 of the least ray
/// offset off that face. The offset (shaders/common/rays.glsl) is 1e-4 of a point's largest
/// coordinate, at least 1e-4, along the G-buffer normal; where a bound lets a ray skip, that
/// normal is within 60 degrees of the face's (its chord is below 1), so the ray starts more
/// than half the offset above the face and, rising, never meets what lies lower. Taken from
/// the extent alone, a small curved mirror far from another would have its curvature counted
/// as flat: a dish of 0.4 with a second mirror 50000 away got tolerance 0.5. `room`: how much
/// nearer the origin (in max(1, |p|)) the face may come and the tolerance still hold.
float onPlaneTolerance(float extent, glm::vec3 lo, glm::vec3 hi, float room = 1.0f) {
    return std::min(1e-5f * extent, 0.4f * 1e-4f * leastMagnitude(lo, hi) / room);
}

float boxDistance(glm::vec3 aLo, glm::vec3 aHi, glm::vec3 bLo, glm::vec3 bHi) {
    return glm::length(glm::max(glm::vec3(0.0f), glm::max(aLo - bHi, bLo - aHi)));
}

/// The most the box [lo, hi] rises above T's plane.
float boxHeight(const CellTriangle& t, glm::vec3 lo, glm::vec3 hi) {
    const glm::vec3 corner = glm::mix(lo, hi, glm::vec3(glm::greaterThan(t.normal, glm::vec3(0.0f))));
    return glm::dot(t.normal, corner - t.v[0]);
}

// Geometry in T's plane (2D, double precision: the bounds below are taken once, at load).
using Vec2 = glm::dvec2;
double cross2(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }

double pointSegmentDistance(Vec2 p, Vec2 a, Vec2 b) {
    const Vec2 ab = b - a;
    const double len2 = glm::dot(ab, ab);
    const double t = len2 > 0.0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
    return glm::length(p - (a + t * ab));
}

/// Whether segments [a, b] and [c, d] meet (touching counts).
bool segmentsMeet(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
    const double d1 = cross2(b - a, c - a), d2 = cross2(b - a, d - a), d3 = cross2(d - c, a - c), d4 = cross2(d - c, b - c);
    if (((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))) return true;
    return pointSegmentDistance(c, a, b) == 0.0 || pointSegmentDistance(d, a, b) == 0.0 || pointSegmentDistance(a, c, d) == 0.0 ||
           pointSegmentDistance(b, c, d) == 0.0;
}

/// How far triangle b lies beyond the farthest edge line of triangle a that has all of b
/// outside (negative where none has; none for a degenerate a).
double gapBeyondEdges(const Vec2 (&a)[3], const Vec2 (&b)[3]) {
    const double turn = cross2(a[1] - a[0], a[2] - a[0]);
    double gap = -INFINITY;
    if (turn == 0.0) return gap;
    for (int i = 0; i < 3; ++i) {
        const Vec2 e = a[(i + 1) % 3] - a[i];
        const double len = glm::length(e);
        double least = INFINITY;
        for (int k = 0; k < 3; ++k) least = std::min(least, -cross2(e, b[k] - a[i]) * (turn > 0.0 ? 1.0 : -1.0) / len);
        gap = std::max(gap, least);
    }
    return gap;
}

/// A lower bound on the distance between two triangles, 0 where they may overlap or touch: the
/// widest gap an edge line of either leaves to the other, which holds one inside its half
/// plane and the other outside (the separating axis test's edges).
double triangleGap(const Vec2 (&a)[3], const Vec2 (&b)[3]) { return std::max(0.0, std::max(gapBeyondEdges(a, b), gapBeyondEdges(b, a))); }

/// Distance from p to the ray from 0 along k.
double pointRayDistance(Vec2 p, Vec2 k) {
    const double len2 = glm::dot(k, k);
    const double t = len2 > 0.0 ? std::max(0.0, glm::dot(p, k) / len2) : 0.0;
    return glm::length(p - t * k);
}

/// Distance from p to the cone {a k1 + b k2 : a, b >= 0} (a triangle's corner: under 180 degrees).
double pointConeDistance(Vec2 p, Vec2 k1, Vec2 k2) {
    const double turn = cross2(k1, k2);
    if ((turn >= 0.0 && cross2(k1, p) >= 0.0 && cross2(p, k2) >= 0.0) || (turn <= 0.0 && cross2(k1, p) <= 0.0 && cross2(p, k2) <= 0.0))
        return 0.0;
    return std::min(pointRayDistance(p, k1), pointRayDistance(p, k2));
}

/// Distance from segment [a, b] to that cone (0 where they meet): the nearest points are a
/// segment's end against the cone, or the cone's apex against the segment; they meet where an
/// end lies in the cone or the segment crosses one of its edges.
double segmentConeDistance(Vec2 a, Vec2 b, Vec2 k1, Vec2 k2) {
    const double da = pointConeDistance(a, k1, k2), db = pointConeDistance(b, k1, k2);
    if (da == 0.0 || db == 0.0) return 0.0;
    // An edge of the cone as a segment long enough to reach past [a, b].
    const double reach = 2.0 * (std::max(glm::length(a), glm::length(b)) + 1.0);
    for (const Vec2 k : {k1, k2}) {
        const double len = glm::length(k);
        if (len > 0.0 && segmentsMeet(a, b, Vec2(0.0), k * (reach / len))) return 0.0;
    }
    return std::min(std::min(da, db), pointSegmentDistance(Vec2(0.0), a, b));
}

/// The sine of the elevation of a point h above T's plane and at least d from T along it.
double elevationSine(double h, double d) { return h <= 0.0 ? 0.0 : h / std::sqrt(h * h + d * d); }

/// Bound on the sine of the elevation above T's front at which a point of U is seen from a
/// point of T (self_test_bound.h); `tolerance` is "on the plane" / "touching". A point y of U
/// h above T's plane and d from T along it is seen from T at most at sine h / sqrt(h^2 + d^2):
/// for a U apart from T, each quarter of U by its highest corner and its distance from T in T's
/// plane; for a U sharing a corner v with T, T lies in its corner's cone at v and both h and
/// d grow in proportion along every line from v, so U's directions from v, in eight pieces,
/// against that cone bound it; across a shared edge, the fold's sine.
// `known`: a bound already found for T; where the boxes' bound is no higher, U cannot raise it
// and the finer bounds are not taken.
float elevationBound(const CellTriangle& t, const CellTriangle& u, float tolerance, float known) {
    float h[3];
    for (int k = 0; k < 3; ++k) h[k] = glm::dot(t.normal, u.v[k] - t.v[0]);
    const float top = std::max(h[0], std::max(h[1], h[2]));
    if (top <= tolerance) return 0.0f;
    const float d = boxDistance(t.lo, t.hi, u.lo, u.hi);
    const float byBoxes = d > tolerance ? std::min(1.0f, top / d) : 1.0f;
    if (byBoxes <= known) return byBoxes;
    int shared = 0, free = -1, corner = -1;
    for (int k = 0; k < 3; ++k) {
        const bool s = u.id[k] == t.id[0] || u.id[k] == t.id[1] || u.id[k] == t.id[2];
        shared += s;
        if (!s) free = k;
        if (s) corner = k;
    }
    // T's plane: a basis along it, and heights along its normal, from T's first corner.
    const glm::dvec3 n(t.normal), origin(t.v[0]);
    const glm::dvec3 ax = glm::normalize(glm::dvec3(t.v[1] - t.v[0]));
    const glm::dvec3 ay = glm::cross(n, ax);
    auto along = [&](glm::dvec3 p) { return Vec2(glm::dot(p - origin, ax), glm::dot(p - origin, ay)); };
    auto height = [&](glm::dvec3 p) { return glm::dot(p - origin, n); };
    if (shared == 0) {
        const Vec2 tt[3] = {along(glm::dvec3(t.v[0])), along(glm::dvec3(t.v[1])), along(glm::dvec3(t.v[2]))};
        const glm::dvec3 c[3] = {glm::dvec3(u.v[0]), glm::dvec3(u.v[1]), glm::dvec3(u.v[2])};
        const Vec2 uu[3] = {along(c[0]), along(c[1]), along(c[2])};
        const double apart = triangleGap(uu, tt);
        if (!(apart > double(tolerance))) return byBoxes;  // U reaches over T, or touches it
        const double whole = elevationSine(top, apart);
        if (whole <= known) return float(whole);
        // Each quarter of U is no nearer than U, and its highest corner is no higher.
        const glm::dvec3 m[3] = {0.5 * (c[1] + c[2]), 0.5 * (c[2] + c[0]), 0.5 * (c[0] + c[1])};
        const glm::dvec3 quarters[4][3] = {{c[0], m[2], m[1]}, {m[2], c[1], m[0]}, {m[1], m[0], c[2]}, {m[0], m[1], m[2]}};
        double e = 0.0;
        for (const auto& q : quarters) {
            const double hq = std::max(height(q[0]), std::max(height(q[1]), height(q[2])));
            if (elevationSine(hq, apart) <= std::max(e, double(known))) continue;
            const Vec2 qq[3] = {along(q[0]), along(q[1]), along(q[2])};
            e = std::max(e, elevationSine(hq, std::max(apart, triangleGap(qq, tt))));
        }
        return std::min(byBoxes, float(std::min(1.0, e)));
    }
    if (shared == 1) {
        int k0 = 0;
        for (int k = 0; k < 3; ++k)
            if (t.id[k] == u.id[corner]) k0 = k;
        const glm::dvec3 v(t.v[k0]);
        const Vec2 k1 = along(glm::dvec3(t.v[(k0 + 1) % 3])) - along(v), k2 = along(glm::dvec3(t.v[(k0 + 2) % 3])) - along(v);
        const glm::dvec3 w1 = glm::dvec3(u.v[(corner + 1) % 3]) - v, w2 = glm::dvec3(u.v[(corner + 2) % 3]) - v;
        constexpr int kPieces = 8;
        double e = 0.0;
        for (int i = 0; i < kPieces; ++i) {
            const glm::dvec3 a = glm::mix(w1, w2, double(i) / kPieces), b = glm::mix(w1, w2, double(i + 1) / kPieces);
            const double hp = std::max(glm::dot(a, n), glm::dot(b, n));
            if (hp <= 0.0) continue;
            const Vec2 pa(glm::dot(a, ax), glm::dot(a, ay)), pb(glm::dot(b, ax), glm::dot(b, ay));
            const double dp = segmentConeDistance(pa, pb, k1, k2);
            if (!(dp > 0.0)) return byBoxes;
            e = std::max(e, elevationSine(hp, dp));
        }
        return std::min(byBoxes, float(std::min(1.0, e)));
    }
    if (shared != 2) return byBoxes;
    const glm::vec3 a = u.v[(free + 1) % 3], b = u.v[(free + 2) % 3], w = u.v[free];
    const glm::vec3 e = glm::normalize(b - a);
    const glm::vec3 foot = a + glm::dot(w - a, e) * e;
    const glm::vec3 up = w - foot;
    // T's own corner off the edge: U's far corner on its side (in T's plane) is a fold past a
    // right angle, which can look down on all of T.
    glm::vec3 across(0.0f);
    for (int k = 0; k < 3; ++k)
        if (t.id[k] != u.id[(free + 1) % 3] && t.id[k] != u.id[(free + 2) % 3]) across = t.v[k] - foot;
    const glm::vec3 flat = up - glm::dot(up, t.normal) * t.normal;
    if (glm::dot(flat, across) >= 0.0f) return 1.0f;
    const float len = glm::length(up);
    return len > 0.0f ? std::min(1.0f, glm::dot(t.normal, up) / len) : 1.0f;
}

/// Whether triangle t meets the box [lo, hi] (touching counts): the separating axis test, the
/// box's three axes, the triangle's normal and the nine cross products of their edges, in
/// double with a little slack so that rounding never separates what touches.
bool triangleMeetsBox(const CellTriangle& t, glm::dvec3 lo, glm::dvec3 hi) {
    const glm::dvec3 centre = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
    const glm::dvec3 v[3] = {glm::dvec3(t.v[0]) - centre, glm::dvec3(t.v[1]) - centre, glm::dvec3(t.v[2]) - centre};
    const glm::dvec3 e[3] = {v[1] - v[0], v[2] - v[1], v[0] - v[2]};
    const double slack = 1e-9 * (glm::length(half) + glm::length(v[0]) + glm::length(e[0]) + glm::length(e[1]));
    auto separates = [&](glm::dvec3 axis) {
        const double p0 = glm::dot(v[0], axis), p1 = glm::dot(v[1], axis), p2 = glm::dot(v[2], axis);
        const double r = half.x * std::abs(axis.x) + half.y * std::abs(axis.y) + half.z * std::abs(axis.z);
        const double s = slack * (std::abs(axis.x) + std::abs(axis.y) + std::abs(axis.z));
        return std::min(p0, std::min(p1, p2)) > r + s || std::max(p0, std::max(p1, p2)) < -r - s;
    };
    for (int a = 0; a < 3; ++a) {
        glm::dvec3 axis(0.0);
        axis[a] = 1.0;
        if (separates(axis)) return false;
        for (int k = 0; k < 3; ++k)
            if (separates(glm::cross(axis, e[k]))) return false;
    }
    return !separates(glm::cross(e[0], e[1]));
}

using PositionIds = std::unordered_map<std::uint64_t, std::vector<std::pair<glm::vec3, std::uint32_t>>>;

/// One id per distinct position (a mesh's seams and two meshes' shared corners repeat them).
std::uint32_t positionId(PositionIds& ids, std::uint32_t& next, glm::vec3 p) {
    std::uint32_t bits[3];
    std::memcpy(bits, &p, sizeof bits);
    const std::uint64_t key = (std::uint64_t(bits[0]) * 73856093u) ^ (std::uint64_t(bits[1]) * 19349663u) ^ (std::uint64_t(bits[2]) * 83492791u);
    auto& bucket = ids[key];
    for (const auto& [q, id] : bucket)
        if (q == p) return id;
    bucket.emplace_back(p, next);
    return next++;
}

/// How much a bound on the sine of an elevation grows for a G-buffer point off its triangle
/// by rounding, for a triangle whose largest coordinate is as large as its least (cellsBound:
/// sqrt(3) pointRounding / (0.48 1e-4) = 0.036 with pointRounding's 1e-6); and the room a move
/// of one mirror mesh that keeps its cells has (selfTestBound): that ratio may double, and a
/// triangle come twice as near the origin (onPlaneTolerance's `room`).
constexpr float kPointRounding = 0.04f;
constexpr float kKeptRoundingRatio = 2.0f;

/// A triangle's (box's) largest coordinate over its least, each at least 1: how the G-buffer
/// point's rounding compares with its ray offset there.
float roundingRatio(glm::vec3 lo, glm::vec3 hi) { return std::max(1.0f, largestMagnitude(lo, hi)) / leastMagnitude(lo, hi); }

/// How far the G-buffer's point may round off its triangle where the coordinates' largest
/// magnitude is `magnitude` (8 float steps of it): far from the origin more than the extent's
/// share of the cells' pad.
float pointRounding(float magnitude) { return 1e-6f * magnitude; }

/// The part of the cells' pad that does not grow with the coordinates' magnitude: four times
/// the mirrors' float rounding, 1e-5 of their extent.
float tolerancePad(float extent) { return 4.0f * (1e-5f * extent); }

/// Kind::Cells (self_test_bound.h), or None where no cell allows a skip.
SelfTestBound cellsBound(const Scene& scene, const std::vector<std::size_t>& mirrors) {
    const BvhBuildInput input = gatherTriangles(scene, mirrors);
    const std::size_t n = input.triangles.size();
    if (n == 0 || n > kSelfTestCellsMaxTriangles) return {};
    std::unordered_map<std::size_t, std::vector<WorldVertex>> world;
    for (const std::size_t m : mirrors) world.emplace(m, worldVertices(scene.meshes[m]));
    PositionIds ids;
    std::uint32_t nextId = 0;
    std::vector<CellTriangle> tris(n);
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (std::size_t i = 0; i < n; ++i) {
        const BvhInputTriangle& in = input.triangles[i];
        const Mesh& mesh = scene.meshes[in.mesh];
        const std::vector<WorldVertex>& wv = world.at(in.mesh);
        CellTriangle& t = tris[i];
        t.v[0] = in.v0;
        t.v[1] = in.v1;
        t.v[2] = in.v2;
        for (int k = 0; k < 3; ++k) t.id[k] = positionId(ids, nextId, t.v[k]);
        t.lo = glm::min(t.v[0], glm::min(t.v[1], t.v[2]));
        t.hi = glm::max(t.v[0], glm::max(t.v[1], t.v[2]));
        lo = glm::min(lo, t.lo);
        hi = glm::max(hi, t.hi);
        const std::size_t first = 3 * std::size_t(in.prim);
        t.degenerate = !orientedFace(wv[mesh.indices[first]], wv[mesh.indices[first + 1]], wv[mesh.indices[first + 2]], t.normal, t.margin);
    }
    const float extent = std::max(glm::length(hi - lo), 1e-30f);
    const FlatBvh bvh = buildBvh(input);

    // Only one mesh's cells are kept after a move: room for it to come twice as near the origin,
    // or round twice as much against its offset (selfTestBound).
    const float roomForMoves = mirrors.size() == 1 ? kKeptRoundingRatio : 1.0f;
    // e_T + margin_T per triangle, by a pruned walk over the BVH, on every core (a 20k-triangle
    // panel visits about 1000 nodes a triangle: every box near its tangent plane may rise above it).
    std::vector<float> limit(n, kSelfTestNoSkip);
    auto walk = [&](std::size_t begin, std::size_t end) {
        std::vector<std::int32_t> stack;
        std::vector<float> bounds;  // per stack entry, its node's bound
        for (std::size_t i = begin; i < end; ++i) {
            const CellTriangle& t = tris[i];
            if (t.degenerate || t.margin >= 1.0f) continue;
            const float onPlane = onPlaneTolerance(extent, t.lo, t.hi, roomForMoves);
            // A node's bound: how high its box may be seen from T (1 where it touches T's box).
            auto nodeBound = [&](const BvhNode& node) {
                const float top = boxHeight(t, node.boundsMin, node.boundsMax);
                if (top <= onPlane) return 0.0f;
                const float d = boxDistance(t.lo, t.hi, node.boundsMin, node.boundsMax);
                return d > onPlane ? std::min(1.0f, top / d) : 1.0f;
            };
            float e = 0.0f;
            stack.assign(1, 0);
            bounds.assign(1, nodeBound(bvh.nodes[0]));
            while (!stack.empty() && e + t.margin < 1.0f) {
                const std::int32_t index = stack.back();
                const float bound = bounds.back();
                stack.pop_back();
                bounds.pop_back();
                if (bound <= e) continue;  // nothing there is seen higher than what is known
                const BvhNode& node = bvh.nodes[std::size_t(index)];
                if (node.count == 0) {
                    // The child that may be seen higher last, so it is walked first: the highest
                    // bound found early prunes the rest.
                    std::int32_t a = index + 1, b = node.first;
                    float ba = nodeBound(bvh.nodes[std::size_t(a)]), bb = nodeBound(bvh.nodes[std::size_t(b)]);
                    if (ba > bb) {
                        std::swap(a, b);
                        std::swap(ba, bb);
                    }
                    stack.push_back(a);
                    bounds.push_back(ba);
                    stack.push_back(b);
                    bounds.push_back(bb);
                    continue;
                }
                for (std::int32_t k = 0; k < node.count; ++k) {
                    const std::uint32_t j = bvh.triangleOrder[std::size_t(node.first + k)];
                    if (j != i && !tris[j].degenerate) e = std::max(e, elevationBound(t, tris[j], onPlane, e));
                }
            }
            // The bound holds for points of T; the G-buffer's point may lie off T by its rounding,
            // up to 8 float steps of the largest coordinate of T's corners (interpolation rounds
            // with them) on each axis, |delta| <= sqrt(3) pointRounding(M). Its ray leaves it
            // off = 1e-4 max(1, |p|) along a normal within 60 degrees of the face's (margin < 1),
            // so whatever it meets lies at least 0.48 off above T's plane, and a point seen at
            // sine s at least 0.48 off / s away; the sine changes by at most |delta| / distance
            // as the viewpoint moves by delta: by 0.036 s M / max(1, least |p| on T) at most
            // (roundingRatio; with room for a move of one mirror mesh that keeps the cells).
            // And a little beyond: the shader's dot product rounds too.
            const float seen = e * (1.0f + kPointRounding * roomForMoves * roundingRatio(t.lo, t.hi));
            if (seen + t.margin < 1.0f) limit[i] = seen + t.margin + 1e-4f;
        }
    };
    const std::size_t threads = std::clamp<std::size_t>(std::thread::hardware_concurrency(), 1, 64);
    const std::size_t chunk = (n + threads - 1) / threads;
    std::vector<std::thread> pool;
    for (std::size_t begin = chunk; begin < n; begin += chunk) pool.emplace_back(walk, begin, std::min(n, begin + chunk));
    walk(0, std::min(n, chunk));
    for (std::thread& th : pool) th.join();

    SelfTestBound out;
    out.kind = SelfTestBound::Kind::Cells;
    out.cellsExtent = extent;
    // With room for the mesh to move out to four times its magnitude and extent (the viewer
    // dragging a mirror keeps its cells): the rounding is far below the tolerance near the origin.
    out.cellsPad = tolerancePad(extent) + pointRounding(4.0f * (largestMagnitude(lo, hi) + extent));
    const glm::vec3 pad(out.cellsPad);
    out.cellsMin = lo - pad;
    const glm::vec3 size = hi - lo + 2.0f * pad;
    out.cellSize = std::max(size.x, std::max(size.y, size.z)) / float(kSelfTestCellsPerSide);
    out.cellCount = glm::clamp(glm::ivec3(glm::ceil(size / out.cellSize)), glm::ivec3(1), glm::ivec3(kSelfTestCellsPerSide));
    out.cells.assign(std::size_t(out.cellCount.x) * std::size_t(out.cellCount.y) * std::size_t(out.cellCount.z), -1.0f);
    bool any = false;
    for (std::size_t i = 0; i < n; ++i) {
        const CellTriangle& t = tris[i];
        if (t.degenerate) continue;
        // Every cell the triangle passes through, each cell grown by the pad (the G-buffer's
        // interpolated point may round off the triangle), so whatever cell a point of it lands
        // in holds it; not every cell of its box, which for a large slanted triangle is mostly
        // cells it never enters (a low-polygon part's threshold spread over its neighbours').
        const glm::ivec3 c0 = glm::clamp(glm::ivec3(glm::floor((t.lo - pad - out.cellsMin) / out.cellSize)), glm::ivec3(0), out.cellCount - 1);
        const glm::ivec3 c1 = glm::clamp(glm::ivec3(glm::floor((t.hi + pad - out.cellsMin) / out.cellSize)), glm::ivec3(0), out.cellCount - 1);
        const bool small = c0 == c1;
        for (int z = c0.z; z <= c1.z; ++z)
            for (int y = c0.y; y <= c1.y; ++y)
                for (int x = c0.x; x <= c1.x; ++x) {
                    const glm::dvec3 cellLo = glm::dvec3(out.cellsMin) + glm::dvec3(x, y, z) * double(out.cellSize) - glm::dvec3(pad);
                    const glm::dvec3 cellHi = cellLo + glm::dvec3(out.cellSize) + 2.0 * glm::dvec3(pad);
                    if (!small && !triangleMeetsBox(t, cellLo, cellHi)) continue;
                    float& cell = out.cells[selfTestCellIndex(out, glm::ivec3(x, y, z))];
                    cell = std::max(cell, limit[i]);
                }
    }
    for (float& cell : out.cells) {
        if (cell < 0.0f) cell = kSelfTestNoSkip;  // no mirror there: never read
        any = any || cell < 1.0f;
    }
    return any ? out : SelfTestBound{};
}

/// Whether a bound made before the move m still holds after it: m is a rotation, a shift and
/// a uniform scale by at most 1, so every angle stays and no height the tests counted as on a
/// plane grows (a larger scale may lift one past the ray offset, which does not grow with it).
bool keepsBound(const glm::mat4& m) {
    const glm::mat3 l(m);
    const float a = glm::dot(l[0], l[0]), b = glm::dot(l[1], l[1]), c = glm::dot(l[2], l[2]);
    const float tolerance = 1e-5f * std::max(a, std::max(b, c));
    return glm::determinant(l) > 0.0f && std::abs(a - b) <= tolerance && std::abs(a - c) <= tolerance &&
           std::abs(glm::dot(l[0], l[1])) <= tolerance && std::abs(glm::dot(l[0], l[2])) <= tolerance &&
           std::abs(glm::dot(l[1], l[2])) <= tolerance && a <= 1.0f + 1e-5f;
}

/// Kind::Convex or Kind::Flat for one mirror mesh, else None.
SelfTestBound wholeMeshBound(const Scene& scene, const std::vector<std::size_t>& mirrors, const SelfTestBound* previous) {
    if (mirrors.size() != 1) return {};
    const std::size_t id = mirrors.front();
    const Mesh& mesh = scene.meshes[id];
    const std::size_t triangles = mesh.triangleCount();
    if (triangles == 0 || double(triangles) * double(mesh.positions.size()) > kSelfTestBoundMaxWork) return {};
    SelfTestBound out;
    // World space exactly as the G-buffer and the BVH see the mesh.
    const std::vector<WorldVertex> world = worldVertices(mesh);
    // Face planes, oriented like the vertex normals, and the largest chord between a face
    // normal and one of its vertex normals: the margin. A chord of 1 or more (a vertex normal
    // 60 degrees or more off its face) makes a margin no unit dot product exceeds: no skip.
    std::vector<glm::vec4> planes;
    std::vector<glm::vec3> faceLo, faceHi;  // each plane's triangle's box
    planes.reserve(triangles);
    float chord = 0.0f;
    for (std::size_t t = 0; t < triangles; ++t) {
        const WorldVertex& a = world[mesh.indices[3 * t]];
        const WorldVertex& b = world[mesh.indices[3 * t + 1]];
        const WorldVertex& c = world[mesh.indices[3 * t + 2]];
        glm::vec3 f;
        float faceChord;
        if (!orientedFace(a, b, c, f, faceChord)) continue;
        chord = std::max(chord, faceChord);
        planes.emplace_back(f, -glm::dot(f, a.position));
        faceLo.push_back(glm::min(a.position, glm::min(b.position, c.position)));
        faceHi.push_back(glm::max(a.position, glm::max(b.position, c.position)));
    }
    // A little beyond the chord: the shader's dot product rounds too.
    out.margin = chord + 1e-4f;
    // Convexity and flatness are the geometry's: the last bound's kind holds for the same
    // object-space mesh, found convex or not, turned, shifted or shrunk (keepsBound). Exactly,
    // any affine move keeps them; but the test passes within a tolerance, and a stretch or
    // an enlargement magnifies relief below it (a ripple of 2e-7 on a flat panel stretched
    // 20000 times is 4e-3 high).
    if (previous && previous->mesh == id && previous->positions == mesh.positions && previous->normals == mesh.normals &&
        previous->indices == mesh.indices && keepsBound(mesh.worldFromObject * glm::inverse(previous->cellsWorldFromObject))) {
        // Cells are the mirrors' together, made anew: the whole-mesh test found nothing.
        out.kind = previous->kind == SelfTestBound::Kind::Cells ? SelfTestBound::Kind::None : previous->kind;
        return out;
    }
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (const WorldVertex& v : world) {
        lo = glm::min(lo, v.position);
        hi = glm::max(hi, v.position);
    }
    // Distances below this are "on the plane": float rounding of the vertices, far below a
    // texel or a ray offset (shaders/common/rays.glsl; onPlaneTolerance, per face).
    const float extent = std::max(glm::length(hi - lo), 1e-30f);
    bool convex = !planes.empty(), flat = convex;
    for (std::size_t i = 0; i < planes.size() && (convex || flat); ++i) {
        const float tolerance = onPlaneTolerance(extent, faceLo[i], faceHi[i]);
        for (const WorldVertex& v : world) {
            const float d = glm::dot(glm::vec3(planes[i]), v.position) + planes[i].w;
            if (d > tolerance) convex = false;
            if (std::abs(d) > tolerance) flat = false;
            if (!convex && !flat) break;
        }
    }
    out.kind = flat ? SelfTestBound::Kind::Flat : convex ? SelfTestBound::Kind::Convex : SelfTestBound::Kind::None;
    return out;
}

}  // namespace

std::size_t selfTestCellIndex(const SelfTestBound& bound, glm::ivec3 cell) {
    return (std::size_t(cell.z) * std::size_t(bound.cellCount.y) + std::size_t(cell.y)) * std::size_t(bound.cellCount.x) +
           std::size_t(cell.x);
}

float selfTestCellAt(const SelfTestBound& bound, glm::vec3 worldPoint) {
    const glm::vec3 q(bound.cellsFromWorld * glm::vec4(worldPoint, 1.0f));
    return bound.cells[selfTestCellIndex(bound, glm::clamp(glm::ivec3(glm::floor((q - bound.cellsMin) / bound.cellSize)), glm::ivec3(0),
                                                           bound.cellCount - 1))];
}

SelfTestBound selfTestBound(const Scene& scene, const std::vector<std::size_t>& mirrors, const SelfTestBound* previous) {
    const Mesh* one = mirrors.size() == 1 ? &scene.meshes[mirrors.front()] : nullptr;
    SelfTestBound out = wholeMeshBound(scene, mirrors, previous);
    // One mirror mesh, the same geometry (compared with the mesh itself: the whole-mesh test
    // skips meshes past its work limit), turned, shifted or shrunk since its cells were made
    // (keepsBound): they hold where its points now map back to (the viewer dragging a concave
    // mirror keeps them).
    if (out.kind == SelfTestBound::Kind::None && one && previous && previous->kind == SelfTestBound::Kind::Cells &&
        previous->mesh == mirrors.front() && previous->positions == one->positions && previous->normals == one->normals && previous->indices == one->indices) {
        const glm::mat4 cellsFromWorld = previous->cellsWorldFromObject * glm::inverse(one->worldFromObject);
        const glm::mat4 move = one->worldFromObject * glm::inverse(previous->cellsWorldFromObject);
        // Where the mesh now lies, its points round with their new magnitude, magnified back in
        // the cells' world by the shrink: kept only while the pad the cells were made with
        // still covers that (a shift far out, or a strong shrink, makes them anew).
        // And nearer the origin its rays leave by a smaller offset, which what the cells took
        // for flat on each triangle (onPlaneTolerance where they were made) must stay below,
        // and its rounding allowance must still cover the triangle (kKeptRoundingRatio).
        const float scale = glm::length(glm::vec3(move[0]));
        float magnitude = 0.0f;
        bool holds = keepsBound(move);
        for (std::size_t t = 0; t + 2 < one->indices.size() && holds; t += 3) {
            glm::vec3 lo(INFINITY), hi(-INFINITY), oldLo(INFINITY), oldHi(-INFINITY);
            for (int k = 0; k < 3; ++k) {
                const glm::vec4 p(one->positions[one->indices[t + std::size_t(k)]], 1.0f);
                const glm::vec3 now(one->worldFromObject * p), then(previous->cellsWorldFromObject * p);
                lo = glm::min(lo, now);
                hi = glm::max(hi, now);
                oldLo = glm::min(oldLo, then);
                oldHi = glm::max(oldHi, then);
            }
            magnitude = std::max(magnitude, largestMagnitude(lo, hi));
            holds = onPlaneTolerance(previous->cellsExtent, oldLo, oldHi, kKeptRoundingRatio) <= 0.4f * 1e-4f * leastMagnitude(lo, hi) / scale &&
                        roundingRatio(lo, hi) <= kKeptRoundingRatio * roundingRatio(oldLo, oldHi);
        }
        if (holds && tolerancePad(previous->cellsExtent) + pointRounding(magnitude) / scale <= previous->cellsPad) {
            SelfTestBound kept = *previous;
            kept.cellsFromWorld = cellsFromWorld;
            return kept;
        }
    }
    if (out.kind == SelfTestBound::Kind::None) out = cellsBound(scene, mirrors);
    if (one) {
        // The mesh's geometry and placement, for the next call after a move.
        out.mesh = mirrors.front();
        out.positions = one->positions;
        out.normals = one->normals;
        out.indices = one->indices;
        out.cellsWorldFromObject = one->worldFromObject;
    }
    return out;
}

}  // namespace cubetrace
