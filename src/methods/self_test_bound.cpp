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

/// The largest height above a face that may count as "on its plane": float rounding of the
/// corners, 1e-5 of the extent the test looks at, but never more than 0.4 of the least ray
/// offset off that face. The offset (shaders/common/rays.glsl) is 1e-4 of a point's largest
/// coordinate, at least 1e-4, along the G-buffer normal; where a bound lets a ray skip, that
/// normal is within 60 degrees of the face's (its chord is below 1), so the ray starts more
/// than half the offset above the face and, rising, never meets what lies lower. Taken from
/// the extent alone, a small curved mirror far from another would have its curvature counted
/// as flat: a dish of 0.4 with a second mirror 50000 away got tolerance 0.5.
float onPlaneTolerance(float extent, glm::vec3 lo, glm::vec3 hi) {
    const glm::vec3 away = glm::max(glm::vec3(0.0f), glm::max(lo, -hi));  // nearest point of the box to 0, per axis
    const float least = std::max(1.0f, std::max(away.x, std::max(away.y, away.z)));
    return std::min(1e-5f * extent, 0.4f * 1e-4f * least);
}

float boxDistance(glm::vec3 aLo, glm::vec3 aHi, glm::vec3 bLo, glm::vec3 bHi) {
    return glm::length(glm::max(glm::vec3(0.0f), glm::max(aLo - bHi, bLo - aHi)));
}

/// The most the box [lo, hi] rises above T's plane.
float boxHeight(const CellTriangle& t, glm::vec3 lo, glm::vec3 hi) {
    const glm::vec3 corner = glm::mix(lo, hi, glm::vec3(glm::greaterThan(t.normal, glm::vec3(0.0f))));
    return glm::dot(t.normal, corner - t.v[0]);
}

/// Bound on the sine of the elevation above T's front at which a point of U is seen from a
/// point of T (self_test_bound.h); `tolerance` is "on the plane" / "touching".
float elevationBound(const CellTriangle& t, const CellTriangle& u, float tolerance) {
    float h[3];
    for (int k = 0; k < 3; ++k) h[k] = glm::dot(t.normal, u.v[k] - t.v[0]);
    const float top = std::max(h[0], std::max(h[1], h[2]));
    if (top <= tolerance) return 0.0f;
    const float d = boxDistance(t.lo, t.hi, u.lo, u.hi);
    if (d > tolerance) return std::min(1.0f, top / d);
    // Touching: only a neighbour across a shared edge has a bound, the sine of its fold.
    int shared = 0, free = -1;
    for (int k = 0; k < 3; ++k) {
        const bool s = u.id[k] == t.id[0] || u.id[k] == t.id[1] || u.id[k] == t.id[2];
        shared += s;
        if (!s) free = k;
    }
    if (shared != 2) return 1.0f;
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
    const float tolerance = 1e-5f * extent;  // float rounding of the corners, as the convex test's
    const FlatBvh bvh = buildBvh(input);

    // e_T + margin_T per triangle, by a pruned walk over the BVH, on every core (a 20k-triangle
    // panel visits about 1000 nodes a triangle: every box near its tangent plane may rise above it).
    std::vector<float> limit(n, kSelfTestNoSkip);
    auto walk = [&](std::size_t begin, std::size_t end) {
        std::vector<std::int32_t> stack;
        std::vector<float> bounds;  // per stack entry, its node's bound
        for (std::size_t i = begin; i < end; ++i) {
            const CellTriangle& t = tris[i];
            if (t.degenerate || t.margin >= 1.0f) continue;
            const float onPlane = onPlaneTolerance(extent, t.lo, t.hi);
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
                    if (j != i && !tris[j].degenerate) e = std::max(e, elevationBound(t, tris[j], onPlane));
                }
            }
            // A little beyond: the shader's dot product rounds too.
            if (e + t.margin < 1.0f) limit[i] = e + t.margin + 1e-4f;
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
    // And the G-buffer's point rounds with the coordinates' magnitude (8 float steps of the
    // largest), which far from the origin is more than the extent's share.
    const glm::vec3 largest = glm::max(glm::abs(lo), glm::abs(hi));
    const float magnitude = std::max(largest.x, std::max(largest.y, largest.z));
    const glm::vec3 pad(4.0f * tolerance + 1e-6f * magnitude);
    out.cellsMin = lo - pad;
    const glm::vec3 size = hi - lo + 2.0f * pad;
    out.cellSize = std::max(size.x, std::max(size.y, size.z)) / float(kSelfTestCellsPerSide);
    out.cellCount = glm::clamp(glm::ivec3(glm::ceil(size / out.cellSize)), glm::ivec3(1), glm::ivec3(kSelfTestCellsPerSide));
    out.cells.assign(std::size_t(out.cellCount.x) * std::size_t(out.cellCount.y) * std::size_t(out.cellCount.z), -1.0f);
    bool any = false;
    for (std::size_t i = 0; i < n; ++i) {
        const CellTriangle& t = tris[i];
        if (t.degenerate) continue;
        // Every cell the triangle's box touches (padded: the G-buffer's interpolated point
        // may round off the triangle), so whatever cell a point of it lands in holds it.
        const glm::ivec3 c0 = glm::clamp(glm::ivec3(glm::floor((t.lo - pad - out.cellsMin) / out.cellSize)), glm::ivec3(0), out.cellCount - 1);
        const glm::ivec3 c1 = glm::clamp(glm::ivec3(glm::floor((t.hi + pad - out.cellsMin) / out.cellSize)), glm::ivec3(0), out.cellCount - 1);
        for (int z = c0.z; z <= c1.z; ++z)
            for (int y = c0.y; y <= c1.y; ++y)
                for (int x = c0.x; x <= c1.x; ++x) {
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
        if (keepsBound(one->worldFromObject * glm::inverse(previous->cellsWorldFromObject))) {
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
