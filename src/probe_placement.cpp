#include "probe_placement.h"

#include <algorithm>
#include <array>
#include <bit>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <thread>
#include <utility>

#include <embree3/rtcore.h>

#include <cubetrace/error.h>

namespace cubetrace {

namespace {

// ---- constants (see the rule in probe_placement.h) --------------------------------------------

/// Mirror surface points, area-weighted over all mirrors together, for the whole scene.
constexpr int kSurfacePoints = 1024;
/// Reflected directions per surface point (default mode), uniform on the hemisphere of the
/// side's normal: 2048 segments in all, enough to tell a probe that answers 99 % from one that
/// answers 98 % (one segment is 0.05 %).
constexpr int kDirectionsPerPoint = 2;
/// Surface points tried in the view-dependent mode (only those the camera sees are kept, one
/// reflected view ray each).
constexpr int kViewPoints = 4096;
/// Sample points per segment, its origin and its (nudged) end included: 16 intervals, about
/// 0.3 m apart on a 5 m ray, so a 0.4 m pillar cannot hide between two of them.
constexpr int kSegmentIntervals = 16;
/// Candidate lattice points over the mirrors' bounds, expanded by kCandidateExpand.
constexpr int kLatticePoints = 216;
constexpr float kCandidateExpand = 1.5f;
/// Candidates taken along reflected segments (at kSegmentCandidateFractions of their length).
constexpr int kSegmentCandidates = 48;
constexpr std::array<float, 2> kSegmentCandidateFractions = {0.35f, 0.7f};
/// Mirror bounds centres tried as candidates (evenly strided when there are more mirrors).
constexpr int kMirrorCentreCandidates = 32;
/// Directions cast from a candidate for the inside test and the clearance (3 x 3 x 3 cube
/// directions less the centre, turned by a fixed rotation off the axes).
constexpr int kProbeDirections = 26;
/// The clearance rule assumes the default probe resolution (512 texels a cube face): a texel
/// at distance D covers about 2 D / 512 (a face spans 90 degrees, tan 45 = 1 each way). A probe
/// must stay kClearanceFootprints footprints of its median seen distance D from the nearest
/// surface: h >= 8 * 2 D / N = D / 32 at the default N = 512 (ProbePlacementOptions::probeSize). Then a surface at distance D seen grazing past that
/// nearest surface (sin of the angle ~ h / D) changes distance by at most about
/// footprint * D / h = D / 8 between neighbouring texels, which the texel planes of the finest
/// test still reconstruct; closer, most texels see the near surface at grazing angles. The
/// nearest surface is the nearest of the kProbeDirections rays' hits, at most about 12 % farther
/// than the true nearest point (the rays are at most about 27 degrees from any direction).
constexpr float kClearanceFootprints = 8.0f;
/// At low resolutions (a texel of a 64² face is 8 of a 512² one) so much clearance may leave
/// too few places to choose from: fewer than this many candidates per probe of the budget,
/// and the rule is halved, down to one footprint, until there are enough (torus at 64²: one
/// place clear by D / 4, which answered nothing with one layer).
constexpr std::size_t kMinCandidatesPerProbe = 2;
/// nearSilhouette(): how far around a segment's end point (in texels of the probes' face) a depth
/// jump of more than kSilhouetteJump (relative) makes the end untrusted. Two texels: the walk
/// distrusts hits within one texel of a discontinuity, and a second covers the texel grid's
/// offset from the end point. 5 %: above the 2 % continuity tolerance plus the slope of a
/// surface seen at 60 degrees over two texels, below a real silhouette's gap.
constexpr float kSilhouetteTexels = 2.0f;
constexpr float kSilhouetteJump = 0.05f;
/// The walk's precision rule (PROBE_HIT_PRECISION, shaders/common/probe_trace.glsl): a hit whose
/// texel plane and a neighbour's part by more than this share of the segment's length, measured
/// along the segment, is unknown.
constexpr float kHitPrecision = 0.01f;
/// Candidates are screened on every 4th segment (512 of 2048); the screen's greedy picks and
/// its best 48 candidates are then scored on all segments.
constexpr int kScreenStride = 4;
constexpr int kShortlist = 48;
/// A probe is added only while it answers more than this share of the segments (4 of 2048):
/// fewer is within the sampling's noise and not worth a bake of K layers.
constexpr float kMinGainFraction = 0.002f;
/// Ray offsets and the nudge of a segment's end, as fractions of the scene's diagonal.
constexpr float kEpsilonFraction = 1e-5f;
constexpr float kEndNudgeFraction = 1e-3f;  ///< of the segment's own length, plus the epsilon
/// A mirror side whose normal meets a surface closer than this share of the mirror's bounds
/// diagonal is no place for a viewer (the back of a mirror against its frame or a wall).
constexpr float kViewerGapFraction = 0.01f;

// ---- Embree scenes: what probes store (every non-mirror mesh) and the mirrors -------------------

struct RayHit {
    float t = 0.0f;
    glm::vec3 normal{0.0f};  ///< geometric normal of the front face (counter-clockwise in the mesh's own space), unit
    bool hit = false;
};

class Geometry {
public:
    Geometry(RTCDevice device, const Scene& scene, bool mirrors) : scene_(rtcNewScene(device)) {
        rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
        rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_MEDIUM);
        for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
            const Mesh& mesh = scene.meshes[m];
            if (scene.isMirror(mesh) != mirrors || mesh.triangleCount() == 0) continue;
            const std::vector<glm::vec3> world = worldPositions(mesh);
            const std::size_t triangles = mesh.triangleCount();
            RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
            auto* p = static_cast<float*>(
                rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), world.size()));
            auto* i = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                         3 * sizeof(std::uint32_t), triangles));
            CT_CHECK(p && i) << "Embree could not allocate the buffers of mesh '" << mesh.name << "'";
            std::memcpy(p, world.data(), world.size() * sizeof(glm::vec3));
            std::memcpy(i, mesh.indices.data(), 3 * triangles * sizeof(std::uint32_t));
            rtcCommitGeometry(g);
            rtcAttachGeometryByID(scene_, g, unsigned(meshes_.size()));
            rtcReleaseGeometry(g);
            // A transform that mirrors the mesh (negative determinant) turns its winding: the
            // front face is then the clockwise one, as glTF defines it.
            const float front = glm::determinant(glm::mat3(mesh.worldFromObject)) < 0.0f ? -1.0f : 1.0f;
            meshes_.push_back({std::move(world), &mesh.indices, front});
        }
        rtcCommitScene(scene_);
    }
    ~Geometry() { rtcReleaseScene(scene_); }
    Geometry(const Geometry&) = delete;
    Geometry& operator=(const Geometry&) = delete;

    bool empty() const { return meshes_.empty(); }

    /// The first hit along o + t d (d unit) for t in (tnear, tfar).
    RayHit first(glm::vec3 o, glm::vec3 d, float tnear, float tfar) const {
        RTCRayHit rh = ray(o, d, tnear, tfar);
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        rtcIntersect1(scene_, &context, &rh);
        RayHit h;
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
        const MeshData& mesh = meshes_[rh.hit.geomID];
        const std::uint32_t* t = &(*mesh.indices)[3 * std::size_t(rh.hit.primID)];
        const glm::vec3 n = mesh.front * glm::cross(mesh.world[t[1]] - mesh.world[t[0]], mesh.world[t[2]] - mesh.world[t[0]]);
        h.hit = true;
        h.t = rh.ray.tfar;
        h.normal = glm::dot(n, n) > 0.0f ? glm::normalize(n) : glm::vec3(0.0f);
        return h;
    }

    bool occluded(glm::vec3 o, glm::vec3 d, float tnear, float tfar) const {
        RTCRayHit rh = ray(o, d, tnear, tfar);
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        rtcOccluded1(scene_, &context, &rh.ray);
        return rh.ray.tfar < 0.0f;
    }

    /// Surfaces crossed by the open segment a -> b, counted up to `limit`. Hits closer than
    /// `eps` to one another count once (a ray through a shared edge meets both triangles).
    int crossings(glm::vec3 a, glm::vec3 b, int limit, float eps) const {
        const glm::vec3 v = b - a;
        const float len = glm::length(v);
        if (len <= 2.0f * eps) return 0;
        const glm::vec3 d = v / len;
        if (limit <= 1) return occluded(a, d, eps, len - eps) ? 1 : 0;
        int count = 0;
        float tnear = eps;
        while (count < limit) {
            const RayHit h = first(a, d, tnear, len - eps);
            if (!h.hit) break;
            ++count;
            tnear = h.t + eps;
        }
        return count;
    }

private:
    static RTCRayHit ray(glm::vec3 o, glm::vec3 d, float tnear, float tfar) {
        RTCRayHit rh{};
        rh.ray.org_x = o.x;
        rh.ray.org_y = o.y;
        rh.ray.org_z = o.z;
        rh.ray.dir_x = d.x;
        rh.ray.dir_y = d.y;
        rh.ray.dir_z = d.z;
        rh.ray.tnear = tnear;
        rh.ray.tfar = tfar;
        rh.ray.mask = ~0u;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        return rh;
    }

    struct MeshData {
        std::vector<glm::vec3> world;
        const std::vector<std::uint32_t>* indices;
        float front;  ///< 1, or -1 where the mesh's transform mirrors it
    };
    RTCScene scene_;
    std::vector<MeshData> meshes_;
};

class Device {
public:
    Device() : device_(rtcNewDevice(nullptr)) { CT_CHECK(device_ != nullptr) << "Embree could not create a device"; }
    ~Device() { rtcReleaseDevice(device_); }
    Device(const Device&) = delete;
    Device& operator=(const Device&) = delete;
    RTCDevice get() const { return device_; }

private:
    RTCDevice device_;
};

// ---- sampling -------------------------------------------------------------------------------

/// A reflected ray from a mirror point to where a probe must follow it: the first non-mirror
/// surface it meets, the first mirror it meets (traced exactly there, so a probe need not see
/// past it), or, for a ray into the sky, the exit of the scene's bounds.
struct Segment {
    glm::vec3 from, to;
    bool surfaceEnd = false;  ///< `to` lies on a surface the probes store (not a mirror, not the sky)
    glm::vec3 normal{0.0f};   ///< that surface's unit geometric normal there (surfaceEnd only)
};

/// R2 low-discrepancy sequence (Roberts 2018): well spread points of [0, 1)^2, no seed.
glm::vec2 r2(std::uint32_t i, glm::vec2 offset) {
    constexpr double a1 = 0.7548776662466927, a2 = 0.5698402909980532;
    return {float(std::fmod(offset.x + a1 * double(i), 1.0)), float(std::fmod(offset.y + a2 * double(i), 1.0))};
}

glm::vec3 hemisphere(glm::vec3 n, glm::vec2 u) {
    const glm::vec3 a = std::abs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    const glm::vec3 t = glm::normalize(glm::cross(n, a)), b = glm::cross(n, t);
    const float cosTheta = u.x, sinTheta = std::sqrt(std::max(0.0f, 1.0f - cosTheta * cosTheta));
    const float phi = 6.2831853f * u.y;
    return glm::normalize(sinTheta * std::cos(phi) * t + sinTheta * std::sin(phi) * b + cosTheta * n);
}

struct MirrorPoint {
    glm::vec3 position, normal;  ///< normal: interpolated shading normal on the front side, unit
    float gap;                   ///< the least free space in front of a side a viewer can look at
};

struct MirrorSurface {
    std::vector<std::array<glm::vec3, 3>> positions, normals;  ///< world space, per triangle
    std::vector<double> cumulativeArea;
    std::vector<float> gaps;  ///< kViewerGapFraction of the triangle's mesh's bounds diagonal

    explicit MirrorSurface(const Scene& scene) {
        double area = 0.0;
        for (const Mesh& mesh : scene.meshes) {
            if (!scene.isMirror(mesh)) continue;
            const std::vector<glm::vec3> world = worldPositions(mesh);
            const glm::mat3 normalFromObject = glm::transpose(glm::inverse(glm::mat3(mesh.worldFromObject)));
            const float gap = kViewerGapFraction * glm::length(scene.worldBounds(mesh).extent());
            for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
                const std::uint32_t* i = &mesh.indices[3 * t];
                const std::array<glm::vec3, 3> p = {world[i[0]], world[i[1]], world[i[2]]};
                const double a = 0.5 * double(glm::length(glm::cross(p[1] - p[0], p[2] - p[0])));
                if (!(a > 0.0)) continue;
                positions.push_back(p);
                normals.push_back({normalFromObject * mesh.normals[i[0]], normalFromObject * mesh.normals[i[1]],
                                   normalFromObject * mesh.normals[i[2]]});
                area += a;
                cumulativeArea.push_back(area);
                gaps.push_back(gap);
            }
        }
    }

    bool empty() const { return cumulativeArea.empty(); }

    /// Point i of n: stratified in area (so every triangle gets its share), R2 inside the triangle.
    MirrorPoint sample(int i, int count) const {
        const double target = (double(i) + 0.5) / double(count) * cumulativeArea.back();
        const std::size_t t = std::min<std::size_t>(
            std::size_t(std::lower_bound(cumulativeArea.begin(), cumulativeArea.end(), target) - cumulativeArea.begin()),
            cumulativeArea.size() - 1);
        const glm::vec2 u = r2(std::uint32_t(i), {0.5f, 0.5f});
        const float s = std::sqrt(u.x);
        const float w0 = 1.0f - s, w1 = s * (1.0f - u.y), w2 = s * u.y;
        const std::array<glm::vec3, 3>& p = positions[t];
        const std::array<glm::vec3, 3>& nn = normals[t];
        const glm::vec3 ng = glm::cross(p[1] - p[0], p[2] - p[0]);
        glm::vec3 n = w0 * nn[0] + w1 * nn[1] + w2 * nn[2];
        if (glm::dot(n, n) < 1e-12f) n = ng;
        n = glm::normalize(n);
        if (glm::dot(n, ng) < 0.0f) n = -n;
        return {w0 * p[0] + w1 * p[1] + w2 * p[2], n, gaps[t]};
    }
};

struct Context {
    const Geometry& solid;    ///< what probes store
    const Geometry& mirrors;  ///< what is traced exactly
    Bounds bounds;            ///< the scene's, padded
    float eps = 0.0f;
    float diagonal = 0.0f;
    float resolution = 512.0f;  ///< the probes' face resolution N: texel footprints are 2 / N
    float clearance = kClearanceFootprints;  ///< the footprints freeSpace asks for

    /// The nearest hit of either scene; `mirror` tells which.
    RayHit nearest(glm::vec3 o, glm::vec3 d, float tnear, float tfar, bool& mirror) const {
        RayHit s = solid.first(o, d, tnear, tfar);
        RayHit m = mirrors.empty() ? RayHit{} : mirrors.first(o, d, tnear, s.hit ? s.t : tfar);
        mirror = m.hit;
        return m.hit ? m : s;
    }

    /// Where o + t d leaves the padded scene bounds (o inside).
    float exit(glm::vec3 o, glm::vec3 d) const {
        float t = std::numeric_limits<float>::infinity();
        for (int a = 0; a < 3; ++a) {
            if (d[a] > 0.0f) t = std::min(t, (bounds.max[a] - o[a]) / d[a]);
            if (d[a] < 0.0f) t = std::min(t, (bounds.min[a] - o[a]) / d[a]);
        }
        return std::max(0.0f, t);
    }

    /// The segment of the reflected ray leaving p (on side n) in direction r, or false when it
    /// has none worth answering.
    bool segment(glm::vec3 p, glm::vec3 n, glm::vec3 r, Segment& s) const {
        const glm::vec3 o = p + n * (10.0f * eps);
        const float far = exit(o, r);
        if (far <= 0.0f) return false;
        bool mirror = false;
        const RayHit h = nearest(o, r, eps, far, mirror);
        const float len = h.hit ? h.t : far;
        if (len <= 20.0f * eps) return false;  // a crease of the mirror itself: nothing to see
        s = {o, o + r * len};
        if (h.hit && !mirror) {
            s.to = o + r * (len - (kEndNudgeFraction * len + eps));
            s.surfaceEnd = true;
            s.normal = h.normal;
        }
        return true;
    }

    /// Whether a viewer may look at side n of the mirror point p: the normal's ray does not
    /// start inside a solid (its first hit, mirrors included, is not a back face) nor in a gap
    /// too thin to look into (the glass of a framed mirror, 5 mm off its backing).
    bool openSide(glm::vec3 p, glm::vec3 n, float gap) const {
        bool mirror = false;
        const RayHit h = nearest(p + n * (10.0f * eps), n, eps, std::numeric_limits<float>::infinity(), mirror);
        return !h.hit || (glm::dot(h.normal, n) < 0.0f && h.t >= gap);
    }
};

std::vector<Segment> viewIndependentSegments(const Context& c, const MirrorSurface& surface) {
    std::vector<Segment> segments;
    segments.reserve(std::size_t(kSurfacePoints) * kDirectionsPerPoint);
    for (int i = 0; i < kSurfacePoints; ++i) {
        const MirrorPoint mp = surface.sample(i, kSurfacePoints);
        std::array<glm::vec3, 2> sides;
        int open = 0;
        for (float s : {1.0f, -1.0f})
            if (c.openSide(mp.position, s * mp.normal, mp.gap)) sides[std::size_t(open++)] = s * mp.normal;
        if (open == 0) continue;
        for (int j = 0; j < kDirectionsPerPoint; ++j) {
            const glm::vec3 n = sides[std::size_t((i + j) % open)];
            const glm::vec3 r = hemisphere(n, r2(std::uint32_t(i * kDirectionsPerPoint + j), {0.25f, 0.75f}));
            Segment s;
            if (c.segment(mp.position, n, r, s)) segments.push_back(s);
        }
    }
    return segments;
}

std::vector<Segment> viewDependentSegments(const Context& c, const MirrorSurface& surface, const Camera& camera) {
    std::vector<Segment> segments;
    for (int i = 0; i < kViewPoints; ++i) {
        const MirrorPoint mp = surface.sample(i, kViewPoints);
        const glm::vec3 v = mp.position - camera.position;
        const float dist = glm::length(v);
        if (dist <= 0.0f) continue;
        const glm::vec3 view = v / dist;
        // Only what the camera sees of the mirrors: nothing in front of the point.
        bool mirror = false;
        const RayHit h = c.nearest(camera.position, view, 0.0f, dist * (1.0f - 1e-4f) - c.eps, mirror);
        if (h.hit) continue;
        const glm::vec3 n = glm::dot(mp.normal, view) > 0.0f ? -mp.normal : mp.normal;
        Segment s;
        if (c.segment(mp.position, n, glm::reflect(view, n), s)) segments.push_back(s);
    }
    return segments;
}

/// The order in which answers() tries a segment's sample points: the end, the origin, then by
/// bisection (middle, quarters, ...), so that most misses stop after one or two lines.
std::array<int, kSegmentIntervals + 1> sampleOrder() {
    std::array<int, kSegmentIntervals + 1> order{};
    std::size_t n = 0;
    order[n++] = kSegmentIntervals;
    order[n++] = 0;
    for (int step = kSegmentIntervals / 2; step >= 1; step /= 2)
        for (int k = step; k < kSegmentIntervals; k += 2 * step) order[n++] = k;
    return order;
}

/// The hit of the `layer`-th surface (0: the first) along p + t d, or no hit.
RayHit layerHit(const Context& c, glm::vec3 p, glm::vec3 d, int layer) {
    float tnear = c.eps;
    for (int n = 0;; ++n) {
        const RayHit h = c.solid.first(p, d, tnear, std::numeric_limits<float>::infinity());
        if (!h.hit || n == layer) return h;
        tnear = h.t + c.eps;
    }
}

/// Four directions across the line from p to x: u, -u, b, -b.
std::array<glm::vec3, 4> across(glm::vec3 w) {
    const glm::vec3 u = glm::normalize(glm::cross(w, std::abs(w.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0)));
    const glm::vec3 b = glm::cross(w, u);
    return {u, -u, b, -b};
}

/// Whether the surface a segment ends on lies near a silhouette as seen from p: the probe
/// trusts no hit on a texel whose neighbour does not continue its surface (docs/tracing.md), so
/// a probe that sees the end point within a couple of texels of a depth discontinuity (of that
/// surface, on the layer it is on) will not answer it. Four lines from p at kSilhouetteTexels
/// texels of the probes' face around the end point must each meet the same layer's surface
/// within kSilhouetteJump of the end point's distance.
bool nearSilhouette(const Context& c, glm::vec3 p, const Segment& s, int layer) {
    const glm::vec3 v = s.to - p;
    const float dist = glm::length(v);
    if (dist <= 2.0f * c.eps) return false;
    const glm::vec3 w = v / dist;
    for (const glm::vec3 off : across(w)) {
        const RayHit h = layerHit(c, p, glm::normalize(w + kSilhouetteTexels * 2.0f / c.resolution * off), layer);
        if (!(h.hit && std::abs(h.t - dist) <= kSilhouetteJump * dist)) return true;
    }
    return false;
}

/// Whether the walk's precision rule would leave the end of s unknown from p: where the texel
/// planes of neighbouring texels part (a crease, a curve), a hit they cannot place within
/// kHitPrecision of the segment's length is unknown. The walk's test is emulated one texel off
/// the end point in the four directions: the end point's plane and the neighbour's plane, their
/// depths on the direction halfway between, that gap turned into a distance along the segment.
/// A short segment that ends at a crease (chrome a few centimetres from the end of a box) needs
/// a probe near enough for its texels to be small against the segment.
bool imprecise(const Context& c, glm::vec3 p, const Segment& s, int layer) {
    const glm::vec3 v = s.to - p;
    const float dist = glm::length(v);
    if (dist <= 2.0f * c.eps) return false;
    const glm::vec3 w = v / dist;
    const glm::vec3 segment = s.to - s.from;
    const float length = glm::length(segment);
    const glm::vec3 n0 = s.normal;
    const float dn = std::max(std::abs(glm::dot(segment, n0)) / std::max(length, 1e-30f), 1e-3f);
    for (const glm::vec3 off : across(w)) {
        const glm::vec3 d1 = glm::normalize(w + 2.0f / c.resolution * off);
        const RayHit h = layerHit(c, p, d1, layer);
        if (!h.hit) return true;
        const glm::vec3 wb = glm::normalize(w + d1);
        const float a0 = glm::dot(wb, n0), a1 = glm::dot(wb, h.normal);
        if (std::abs(a0) < 1e-6f || std::abs(a1) < 1e-6f) return true;  // a plane seen edge-on
        const float t0 = glm::dot(v, n0) / a0, t1 = glm::dot(h.t * d1, h.normal) / a1;
        if (std::abs(t0 - t1) * std::abs(a0) / dn > kHitPrecision * length) return true;
    }
    return false;
}

/// A probe at p answers s when every sample point of s lies within the first `layers`
/// surfaces seen from p: fewer than `layers` crossings on the line from p to it, and the
/// surface it ends on is not at a silhouette from p. Direct when no line crosses a surface at
/// all (what a single layer answers); precise when the walk's precision rule would also pass
/// its end (imprecise()).
struct Answer {
    bool answered = false, direct = false, precise = false;  ///< direct and precise only where answered
};

Answer answers(const Context& c, glm::vec3 p, const Segment& s, int layers) {
    static const std::array<int, kSegmentIntervals + 1> order = sampleOrder();
    bool direct = true;
    int endLayer = 0;
    for (int k : order) {
        const glm::vec3 x = glm::mix(s.from, s.to, float(k) / float(kSegmentIntervals));
        const int crossed = c.solid.crossings(p, x, layers, c.eps);
        if (crossed >= layers) return {};
        if (k == kSegmentIntervals) endLayer = crossed;
        direct = direct && crossed == 0;
    }
    if (s.surfaceEnd && nearSilhouette(c, p, s, endLayer)) return {};
    return {true, direct, !(s.surfaceEnd && imprecise(c, p, s, endLayer))};
}

/// Fixed directions off the axes, so that no ray runs along an axis-aligned wall or through
/// the edges and corners of an axis-aligned room.
std::array<glm::vec3, kProbeDirections> probeDirections() {
    const glm::vec3 axis = glm::normalize(glm::vec3(0.31f, 0.79f, 0.53f));
    const float angle = 0.37f, cs = std::cos(angle), sn = std::sin(angle);
    std::array<glm::vec3, kProbeDirections> dirs;
    std::size_t k = 0;
    for (int x = -1; x <= 1; ++x)
        for (int y = -1; y <= 1; ++y)
            for (int z = -1; z <= 1; ++z) {
                if (x == 0 && y == 0 && z == 0) continue;
                const glm::vec3 d = glm::normalize(glm::vec3(x, y, z));
                // Rodrigues' rotation about `axis`.
                dirs[k++] = glm::normalize(d * cs + glm::cross(axis, d) * sn + axis * glm::dot(axis, d) * (1.0f - cs));
            }
    return dirs;
}

/// Free space for a probe: not inside closed geometry (most of the fixed rays' first hits are
/// back faces: parity through a closed surface) and clear of every surface by c.clearance
/// (kClearanceFootprints, or less at low resolutions) texel footprints at the median distance
/// it sees. Mirrors are no obstacle: probes do not store them.
bool freeSpace(const Context& c, glm::vec3 p) {
    static const std::array<glm::vec3, kProbeDirections> dirs = probeDirections();
    std::array<float, kProbeDirections> dist;
    int back = 0;
    float nearest = std::numeric_limits<float>::infinity();
    for (std::size_t k = 0; k < dirs.size(); ++k) {
        const RayHit h = c.solid.first(p, dirs[k], 0.0f, std::numeric_limits<float>::infinity());
        dist[k] = h.hit ? h.t : c.diagonal;
        if (!h.hit) continue;
        back += glm::dot(h.normal, dirs[k]) > 0.0f;
        nearest = std::min(nearest, h.t);
    }
    if (2 * back > kProbeDirections) return false;
    std::nth_element(dist.begin(), dist.begin() + kProbeDirections / 2, dist.end());
    const float median = dist[kProbeDirections / 2];
    return nearest >= c.clearance * 2.0f * median / c.resolution;
}

std::vector<glm::vec3> candidates(const Scene& scene, const Context& c, const std::vector<Segment>& segments) {
    std::vector<glm::vec3> out;
    Bounds mirrors;
    std::vector<glm::vec3> centres;
    for (const Mesh& mesh : scene.meshes)
        if (scene.isMirror(mesh)) {
            const Bounds b = scene.worldBounds(mesh);
            mirrors.extend(b);
            centres.push_back(b.center());
        }
    // The union's centre and the mirrors' own centres (in free space for a probe when nothing
    // but the mirror is around them).
    out.push_back(mirrors.center());
    const std::size_t stride = std::max<std::size_t>(1, (centres.size() + kMirrorCentreCandidates - 1) / kMirrorCentreCandidates);
    for (std::size_t i = 0; i < centres.size(); i += stride) out.push_back(centres[i]);
    // Around what the reflected rays meet: points along an even spread of the segments.
    const std::size_t step = std::max<std::size_t>(1, segments.size() / kSegmentCandidates);
    for (std::size_t i = 0; i < segments.size(); i += step)
        for (float f : kSegmentCandidateFractions) out.push_back(glm::mix(segments[i].from, segments[i].to, f));
    std::vector<glm::vec3> kept;
    for (const glm::vec3& p : out)
        if (freeSpace(c, p)) kept.push_back(p);
    // A regular lattice over the mirrors' bounds, expanded (and thickened for flat mirrors).
    // Where none of it is free (a mirror shut in a closed box), wider lattices, up to one that
    // spans the scene.
    const glm::vec3 half = 0.5f * mirrors.extent();
    const float radius = glm::length(half);
    const glm::vec3 sceneHalf = 0.5f * c.bounds.extent() + glm::abs(mirrors.center() - c.bounds.center());
    for (float expand = kCandidateExpand;; expand *= 2.0f) {
        const glm::vec3 h = glm::min(expand * glm::max(half, glm::vec3(0.25f * radius)), glm::max(sceneHalf, half));
        const float cell = std::cbrt(8.0f * h.x * h.y * h.z / float(kLatticePoints));
        const glm::ivec3 n = glm::max(glm::ivec3(1), glm::ivec3(glm::round(2.0f * h / cell)));
        std::size_t found = 0;
        for (int x = 0; x < n.x; ++x)
            for (int y = 0; y < n.y; ++y)
                for (int z = 0; z < n.z; ++z) {
                    const glm::vec3 p = mirrors.center() - h + 2.0f * h * (glm::vec3(x, y, z) + 0.5f) / glm::vec3(n);
                    if (freeSpace(c, p)) {
                        kept.push_back(p);
                        ++found;
                    }
                }
        if (found > 0 || glm::all(glm::greaterThanEqual(h, sceneHalf)) || expand > 64.0f) break;
    }
    return kept;
}

template <typename F>
void parallelFor(std::size_t n, F&& f) {
    const unsigned threads = std::max(1u, std::min(std::thread::hardware_concurrency(), 16u));
    std::atomic<std::size_t> next{0};
    auto work = [&] {
        for (std::size_t i; (i = next.fetch_add(1)) < n;) f(i);
    };
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
}

/// Which segments each candidate answers, one bit each, which of them it answers directly, and
/// which of them precisely enough for the walk's precision rule.
struct Coverage {
    std::size_t segments = 0, words = 0, rows = 0;
    std::vector<std::uint64_t> answered, direct, precise;  ///< rows x words

    /// (segments answered, answered directly), compared lexicographically.
    std::pair<std::size_t, std::size_t> score(std::size_t row) const {
        std::size_t a = 0, d = 0;
        for (std::size_t w = 0; w < words; ++w) {
            a += std::size_t(std::popcount(answered[row * words + w]));
            d += std::size_t(std::popcount(direct[row * words + w]));
        }
        return {a, d};
    }
};

Coverage evaluate(const Context& c, const std::vector<glm::vec3>& cands, const std::vector<std::size_t>& rows,
                  const std::vector<Segment>& segments, int layers) {
    Coverage cov;
    cov.segments = segments.size();
    cov.words = (segments.size() + 63) / 64;
    cov.rows = rows.size();
    cov.answered.assign(cov.rows * cov.words, 0);
    cov.direct.assign(cov.rows * cov.words, 0);
    cov.precise.assign(cov.rows * cov.words, 0);
    parallelFor(rows.size(), [&](std::size_t r) {
        for (std::size_t s = 0; s < segments.size(); ++s) {
            const Answer a = answers(c, cands[rows[r]], segments[s], layers);
            const std::uint64_t bit = std::uint64_t(1) << (s % 64);
            const std::size_t word = r * cov.words + s / 64;
            if (a.answered) cov.answered[word] |= bit;
            if (a.direct) cov.direct[word] |= bit;
            if (a.precise) cov.precise[word] |= bit;
        }
    });
    return cov;
}

/// Greedy over one of the coverage's bit sets (`bits`: answered or precise): the row that
/// answers the most segments not yet answered by the picks; among equals, the one that answers
/// the most of them directly (deeper layers are the less certain answers), then the lowest row.
/// Goes on from `picks` and stops at `budget` rows, or when a row would add no more than
/// kMinGainFraction of the segments (the first row is always taken when it answers any).
std::vector<std::size_t> greedy(const Coverage& cov, const std::vector<std::uint64_t>& bits, int budget,
                                std::vector<std::size_t> picks = {}) {
    std::vector<std::uint64_t> covered(cov.words, 0);
    for (std::size_t k : picks)
        for (std::size_t w = 0; w < cov.words; ++w) covered[w] |= bits[k * cov.words + w];
    const std::size_t minGain = std::size_t(kMinGainFraction * float(cov.segments));
    while (int(picks.size()) < budget) {
        std::size_t best = cov.rows, bestGain = 0, bestDirect = 0;
        for (std::size_t k = 0; k < cov.rows; ++k) {
            std::size_t gain = 0, gainDirect = 0;
            for (std::size_t w = 0; w < cov.words; ++w) {
                gain += std::size_t(std::popcount(bits[k * cov.words + w] & ~covered[w]));
                gainDirect += std::size_t(std::popcount(bits[k * cov.words + w] & cov.direct[k * cov.words + w] & ~covered[w]));
            }
            if (gain > bestGain || (gain == bestGain && gain > 0 && gainDirect > bestDirect)) {
                bestGain = gain;
                bestDirect = gainDirect;
                best = k;
            }
        }
        if (best == cov.rows || (!picks.empty() && bestGain <= minGain)) break;
        picks.push_back(best);
        for (std::size_t w = 0; w < cov.words; ++w) covered[w] |= bits[best * cov.words + w];
    }
    return picks;
}

/// The placement's two passes: probes for the segments they answer at all, then, with what is
/// left of the budget, probes for the segments those answer only too coarsely for the walk's
/// precision rule (short segments ending at creases, which need a probe close by).
std::vector<std::size_t> place(const Coverage& cov, int budget) {
    return greedy(cov, cov.precise, budget, greedy(cov, cov.answered, budget));
}

}  // namespace

std::vector<glm::vec3> placeProbes(const Scene& scene, const ProbePlacementOptions& options) {
    CT_CHECK_AS(ErrorKind::Usage, options.budget >= 1) << "the probe budget is " << options.budget << ", must be at least 1";
    CT_CHECK_AS(ErrorKind::Usage, options.layers >= 1) << "probe layers are " << options.layers << ", must be at least 1";
    const MirrorSurface surface(scene);
    if (surface.empty()) return {};

    const Device device;
    const Geometry solid(device.get(), scene, false), mirrorGeometry(device.get(), scene, true);
    Context c{solid, mirrorGeometry, scene.worldBounds()};
    c.diagonal = std::max(glm::length(c.bounds.extent()), 1e-6f);
    c.eps = kEpsilonFraction * c.diagonal;
    c.resolution = float(options.probeSize);
    c.bounds.min -= glm::vec3(0.01f * c.diagonal);
    c.bounds.max += glm::vec3(0.01f * c.diagonal);

    const std::vector<Segment> segments =
        options.viewDependent ? viewDependentSegments(c, surface, scene.camera) : viewIndependentSegments(c, surface);
    std::vector<glm::vec3> cands = candidates(scene, c, segments);
    while (cands.size() < kMinCandidatesPerProbe * std::size_t(options.budget) && c.clearance > 1.0f) {
        c.clearance *= 0.5f;
        cands = candidates(scene, c, segments);
    }
    if (cands.empty()) {
        Bounds b;
        for (const Mesh& mesh : scene.meshes)
            if (scene.isMirror(mesh)) b.extend(scene.worldBounds(mesh));
        return {b.center()};  // no free space found: the old rule's place
    }

    // Screening on every kScreenStride-th segment, then the full count for a shortlist: the
    // subset's greedy picks and its best kShortlist candidates by their own score.
    std::vector<std::size_t> shortlist(cands.size());
    for (std::size_t k = 0; k < cands.size(); ++k) shortlist[k] = k;
    if (cands.size() > std::size_t(kShortlist)) {
        std::vector<Segment> subset;
        for (std::size_t s = 0; s < segments.size(); s += kScreenStride) subset.push_back(segments[s]);
        const Coverage screen = evaluate(c, cands, shortlist, subset, options.layers);
        std::vector<bool> keep(cands.size(), false);
        for (std::size_t k : place(screen, options.budget)) keep[k] = true;
        std::vector<std::size_t> byScore = shortlist;
        std::stable_sort(byScore.begin(), byScore.end(), [&](std::size_t a, std::size_t b) {
            return screen.score(a) > screen.score(b);
        });
        for (std::size_t i = 0; i < std::size_t(kShortlist); ++i) keep[byScore[i]] = true;
        shortlist.clear();
        for (std::size_t k = 0; k < cands.size(); ++k)
            if (keep[k]) shortlist.push_back(k);
    }
    const Coverage full = evaluate(c, cands, shortlist, segments, options.layers);
    std::vector<glm::vec3> probes;
    for (std::size_t k : place(full, options.budget)) probes.push_back(cands[shortlist[k]]);
    if (probes.empty()) probes.push_back(cands.front());
    return probes;
}

}  // namespace cubetrace
