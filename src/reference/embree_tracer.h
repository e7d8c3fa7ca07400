// The exact CPU reference: Embree traces the very rays the GPU methods trace (reflectionRays()
// of rays.h, read back from the G-buffer) through the very triangles the GPU draws
// (worldVertices() of gpu_scene.h), and shades the first hit with the C++ twin of the GLSL
// shading (reference/shading.h). It is the ground truth of every accuracy figure.
//
// A path. The ray given is the reflection off the G-buffer mirror, the first reflection of the
// path. Where a segment ends on another mirror, the path reflects again: new origin = hit +
// rayOffset(hit) * n (the rule of rays.h), new direction = reflect(d, n), n being the
// interpolated shading normal faced toward the incoming ray, as the G-buffer faces it toward
// the camera. `maxBounces` counts every reflection including the G-buffer mirror's, so a path
// has at most maxBounces segments. When the budget is spent on a mirror, the path ends there:
// status Hit on that mirror and radiance 0 (black), since nothing more is known of what the
// mirror shows; GPU methods with the same budget are expected to stop the same way.
//
// Colour. radiance = product of the reflectances of the mirrors the path hit after leaving the
// G-buffer mirror, times the radiance where it ended (shadeSurface on a diffuse surface,
// skyRadiance for a segment that leaves the scene). The G-buffer mirror's own reflectance is
// applied by compose (and by referenceImage() below), not here.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include <cubetrace/renderer.h>
#include <cubetrace/scene.h>

#include "passes/gpu_scene.h"
#include "reference/rays.h"

namespace cubetrace {

/// How a ray (or one segment of its path) ended: RayStatus of rays.h, shared with the GPU
/// methods. The reference itself reports only Hit and Sky.
using TraceStatus = RayStatus;

/// The most reflections a reference path may have (ReferenceTraceOptions::maxBounces): a
/// sanity bound, far above what any figure uses; memory grows with the budget, not with it.
inline constexpr int kMaxReferenceBounces = 16;

inline constexpr std::uint32_t kNoMesh = std::numeric_limits<std::uint32_t>::max();

/// Where one segment of a path ended.
struct ReferenceVertex {
    glm::vec3 position{std::numeric_limits<float>::infinity()};  ///< hit point; +inf for Sky
    std::uint32_t mesh = kNoMesh;                                ///< mesh hit; kNoMesh for Sky
    TraceStatus status = TraceStatus::None;
};

/// The reference answer for one ray: how its path ended.
struct ReferenceHit {
    TraceStatus status = TraceStatus::None;  ///< Hit or Sky
    /// Extra mirror reflections after the G-buffer mirror; the path has bounces + 1 segments.
    int bounces = 0;
    glm::vec3 position{std::numeric_limits<float>::infinity()};  ///< final hit point; +inf for Sky
    glm::vec3 origin{0.0f};     ///< origin of the final segment (the ray's own origin when bounces = 0)
    glm::vec3 direction{0.0f};  ///< unit direction of the final segment
    std::uint32_t mesh = kNoMesh;       ///< mesh of the final hit
    std::uint32_t primitive = kNoMesh;  ///< triangle of the final hit within that mesh
    glm::vec3 radiance{0.0f};           ///< linear RGB reflected radiance (see the file comment)
};

/// Every segment end of a batch of paths, maxBounces slots per ray. Kept apart from
/// ReferenceHit, and only on request: a fixed array for the largest budget inside every hit
/// would make it several times larger, and first-touching that memory costs more than the
/// tracing itself (measured: 224-byte hits took longer to allocate than to trace).
struct ReferencePaths {
    int maxBounces = 0;
    std::vector<ReferenceVertex> vertices;  ///< ray i's segment k ends at vertices[i * maxBounces + k]

    /// The ends of ray i's segments, k = 0..hit.bounces (the last repeats the final hit).
    std::span<const ReferenceVertex> path(std::size_t ray, const ReferenceHit& hit) const {
        return {vertices.data() + ray * std::size_t(maxBounces), std::size_t(hit.bounces) + 1};
    }
};

struct ReferenceTraceOptions {
    /// Reflections a path may have in total, the G-buffer mirror's included (1 = no bounce
    /// off a second mirror). At most kMaxReferenceBounces.
    int maxBounces = 3;
    /// Worker threads; 0 = std::thread::hardware_concurrency().
    int threads = 0;
    /// Called on the calling thread about every `progressIntervalSeconds` with (done, total)
    /// rays, and once more when all are done. May be empty.
    std::function<void(std::size_t done, std::size_t total)> progress = {};
    double progressIntervalSeconds = 0.5;
};

/// A first hit of a single ray, before any shading.
struct SurfaceHit {
    float t = 0.0f;             ///< ray parameter of the hit (direction as given)
    glm::vec3 position{0.0f};   ///< on the triangle (barycentric blend of its corners)
    glm::vec3 normal{0.0f};     ///< interpolated unit shading normal, faced toward the ray origin
    glm::vec2 uv{0.0f};
    std::uint32_t mesh = kNoMesh, primitive = kNoMesh;
    glm::vec2 barycentric{0.0f};  ///< Embree's (u, v): weights of corners 1 and 2
};

/// An Embree scene of every mesh of a Scene (geometry ID = mesh index, world-space triangles
/// from worldVertices()), with the materials, textures and lighting needed to shade hits. It
/// copies what it needs, so the Scene need not outlive it. Tracing is thread-safe.
class ReferenceTracer {
public:
    /// Builds the BVH (RTC_BUILD_QUALITY_HIGH, robust traversal). Throws Error(Internal) with
    /// Embree's message if Embree fails.
    explicit ReferenceTracer(const Scene& scene, const SkyColors& sky = {});
    ~ReferenceTracer();
    ReferenceTracer(ReferenceTracer&&) noexcept;
    ReferenceTracer& operator=(ReferenceTracer&&) noexcept;
    ReferenceTracer(const ReferenceTracer&) = delete;
    ReferenceTracer& operator=(const ReferenceTracer&) = delete;

    /// Traces every ray on all cores; hits[i] belongs to ray i. Time the call for rays/s.
    std::vector<ReferenceHit> trace(std::span<const ReflectionRay> rays, const ReferenceTraceOptions& options = {}) const;
    /// The same, also recording the end of every segment of every path into `paths`.
    std::vector<ReferenceHit> trace(std::span<const ReflectionRay> rays, const ReferenceTraceOptions& options,
                                    ReferencePaths& paths) const;

    /// One path (the same code trace() runs per ray). When `path` is not empty it must hold
    /// maxBounces entries; entry k receives the end of segment k, for k = 0..bounces.
    ReferenceHit tracePath(glm::vec3 origin, glm::vec3 direction, int maxBounces = 3,
                           std::span<ReferenceVertex> path = {}) const;

    /// The exact first hit along origin + t * direction, t in [0, inf), or false for none.
    bool intersect(glm::vec3 origin, glm::vec3 direction, SurfaceHit& hit) const;

private:
    std::vector<ReferenceHit> traceBatch(std::span<const ReflectionRay> rays, const ReferenceTraceOptions& options,
                                         ReferencePaths* paths) const;
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// The reference image: `rendered` (an image of the same frame, row 0 = top) with every ray's
/// pixel replaced by reflectance(G-buffer mirror) * reference radiance, encoded as the compose
/// pass encodes it (linearToSrgb, then rounded to 8 bits). `hits[i]` belongs to `rays[i]`,
/// whose pixel index is in GL row order (row 0 = bottom).
Image referenceImage(const Scene& scene, const Image& rendered, std::span<const ReflectionRay> rays,
                     std::span<const ReferenceHit> hits);

}  // namespace cubetrace
