#include "probe_placement.h"

#include <algorithm>
#include <limits>

#include "passes/probes.h"
#include "reference/embree_tracer.h"

namespace cubetrace {

namespace {

constexpr int kSamplesPerMirror = 1500;
constexpr int kSegmentSamples = 8;

struct Segment {
    glm::vec3 from, to;  // a reflected ray from the mirror to the diffuse surface it meets
};

// First hit that is not on a mirror (mirrors are traced exactly and never stored by probes
// in the default --self exact mode).
bool firstDiffuseHit(const ReferenceTracer& tracer, const Scene& scene, glm::vec3 o, glm::vec3 d, SurfaceHit& hit) {
    for (int k = 0; k < 16; ++k) {
        if (!tracer.intersect(o, d, hit)) return false;
        if (!scene.isMirror(scene.meshes[hit.mesh])) return true;
        o = hit.position + d * (1e-4f * (1.0f + glm::length(hit.position)));
    }
    return false;
}

bool sees(const ReferenceTracer& tracer, const Scene& scene, glm::vec3 from, glm::vec3 target) {
    const glm::vec3 d = target - from;
    const float len = glm::length(d);
    if (len <= 0.0f) return true;
    SurfaceHit hit;
    if (!firstDiffuseHit(tracer, scene, from, d / len, hit)) return true;
    return hit.t >= len * (1.0f - 1e-3f);
}

// A probe can answer for a ray when the ray never passes behind a surface as seen from the
// probe: every point of the segment, the end included, in its direct view (sampled).
bool answers(const ReferenceTracer& tracer, const Scene& scene, glm::vec3 probe, const Segment& s) {
    for (int k = 1; k <= kSegmentSamples; ++k)
        if (!sees(tracer, scene, probe, glm::mix(s.from, s.to, float(k) / float(kSegmentSamples)))) return false;
    return true;
}

// Distance to the nearest diffuse surface over 26 directions. A probe close to a surface sees
// it at grazing angles over most of its texels, where texel planes reconstruct it poorly.
float clearance(const ReferenceTracer& tracer, const Scene& scene, glm::vec3 p) {
    float nearest = std::numeric_limits<float>::infinity();
    for (int x = -1; x <= 1; ++x)
        for (int y = -1; y <= 1; ++y)
            for (int z = -1; z <= 1; ++z) {
                if (x == 0 && y == 0 && z == 0) continue;
                SurfaceHit hit;
                if (firstDiffuseHit(tracer, scene, p, glm::normalize(glm::vec3(x, y, z)), hit))
                    nearest = std::min(nearest, glm::length(hit.position - p));
            }
    return nearest;
}

}  // namespace

std::vector<glm::vec3> placeProbes(const Scene& scene, const ProbePlacementOptions& options) {
    std::vector<glm::vec3> probes = defaultProbeCenters(scene);
    if (options.probesPerMirror <= 1) return probes;
    const ReferenceTracer tracer(scene);
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        const Mesh& mesh = scene.meshes[m];
        if (!scene.isMirror(mesh)) continue;
        const Bounds b = scene.worldBounds(mesh);
        const glm::vec3 center = b.center();
        // What the mirror reflects toward the camera: surface points of reflected rays.
        const std::vector<glm::vec3> world = worldPositions(mesh);
        std::vector<Segment> targets;
        const std::size_t triangles = mesh.triangleCount();
        const std::size_t stride = std::max<std::size_t>(1, triangles / kSamplesPerMirror);
        const glm::mat3 normalFromObject = glm::transpose(glm::inverse(glm::mat3(mesh.worldFromObject)));
        for (std::size_t t = 0; t < triangles; t += stride) {
            const std::uint32_t* i = &mesh.indices[3 * t];
            const glm::vec3 p = (world[i[0]] + world[i[1]] + world[i[2]]) / 3.0f;
            glm::vec3 n = glm::normalize(normalFromObject * (mesh.normals[i[0]] + mesh.normals[i[1]] + mesh.normals[i[2]]));
            const glm::vec3 view = glm::normalize(p - scene.camera.position);
            if (glm::dot(n, view) > 0.0f) n = -n;
            // Only what the camera sees of the mirror: its first hit toward p must be p itself.
            SurfaceHit direct;
            if (!tracer.intersect(scene.camera.position, view, direct) || direct.mesh != m ||
                glm::length(direct.position - p) > 1e-3f * (1.0f + glm::length(p - scene.camera.position)))
                continue;
            SurfaceHit hit;
            const glm::vec3 d = glm::reflect(view, n);
            const glm::vec3 o = p + n * (1e-4f * (1.0f + glm::length(p)));
            if (firstDiffuseHit(tracer, scene, o, d, hit)) targets.push_back({o, hit.position});
        }
        if (targets.empty()) continue;
        std::vector<bool> seen(targets.size(), false);
        for (const glm::vec3& probe : probes)
            for (std::size_t k = 0; k < targets.size(); ++k)
                if (!seen[k] && answers(tracer, scene, probe, targets[k])) seen[k] = true;
        // Candidates: 26 directions (cube corners, edges, faces) at 0.5, 0.8, 1.1 and 1.4 of the half
        // diagonal of the mirror's bounds, where they see the mirror's centre.
        std::vector<glm::vec3> candidates;
        const float radius = 0.5f * glm::length(b.extent());
        for (int x = -1; x <= 1; ++x)
            for (int y = -1; y <= 1; ++y)
                for (int z = -1; z <= 1; ++z) {
                    if (x == 0 && y == 0 && z == 0) continue;
                    const glm::vec3 dir = glm::normalize(glm::vec3(x, y, z));
                    for (float f : {0.5f, 0.8f, 1.1f, 1.4f}) {
                        const glm::vec3 c = center + dir * (f * radius);
                        if (sees(tracer, scene, c, center) && clearance(tracer, scene, c) >= 0.3f * radius) candidates.push_back(c);
                    }
                }
        for (int added = 1; added < options.probesPerMirror; ++added) {
            std::size_t best = candidates.size(), bestGain = 0;
            for (std::size_t c = 0; c < candidates.size(); ++c) {
                std::size_t gain = 0;
                for (std::size_t k = 0; k < targets.size(); ++k) gain += !seen[k] && answers(tracer, scene, candidates[c], targets[k]);
                if (gain > bestGain) {
                    bestGain = gain;
                    best = c;
                }
            }
            if (best == candidates.size()) break;  // nothing more to see from any candidate
            probes.push_back(candidates[best]);
            for (std::size_t k = 0; k < targets.size(); ++k)
                if (!seen[k] && answers(tracer, scene, candidates[best], targets[k])) seen[k] = true;
            candidates.erase(candidates.begin() + std::ptrdiff_t(best));
        }
    }
    return probes;
}

}  // namespace cubetrace
