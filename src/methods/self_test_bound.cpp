#include "methods/self_test_bound.h"

#include <algorithm>
#include <cmath>

#include "passes/gpu_scene.h"

namespace cubetrace {

SelfTestBound selfTestBound(const Scene& scene, const std::vector<std::size_t>& mirrors, const SelfTestBound* previous) {
    if (mirrors.size() != 1) return {};
    const std::size_t id = mirrors.front();
    const Mesh& mesh = scene.meshes[id];
    const std::size_t triangles = mesh.triangleCount();
    if (triangles == 0 || double(triangles) * double(mesh.positions.size()) > kSelfTestBoundMaxWork) return {};
    SelfTestBound out{.mesh = id, .positions = mesh.positions, .normals = mesh.normals, .indices = mesh.indices};
    // World space exactly as the G-buffer and the BVH see the mesh.
    const std::vector<WorldVertex> world = worldVertices(mesh);
    // Face planes, oriented like the vertex normals, and the largest chord between a face
    // normal and one of its vertex normals: the margin. A chord of 1 or more (a vertex normal
    // 60 degrees or more off its face) makes a margin no unit dot product exceeds: no skip.
    std::vector<glm::vec4> planes;
    planes.reserve(triangles);
    float chord = 0.0f;
    for (std::size_t t = 0; t < triangles; ++t) {
        const std::uint32_t a = mesh.indices[3 * t], b = mesh.indices[3 * t + 1], c = mesh.indices[3 * t + 2];
        glm::vec3 f = glm::cross(world[b].position - world[a].position, world[c].position - world[a].position);
        const float area2 = glm::length(f);
        if (!(area2 > 0.0f)) continue;  // degenerate: no plane, no pixel of its own
        f /= area2;
        if (glm::dot(f, world[a].normal + world[b].normal + world[c].normal) < 0.0f) f = -f;
        for (std::uint32_t v : {a, b, c}) chord = std::max(chord, glm::length(world[v].normal - f));
        planes.emplace_back(f, -glm::dot(f, world[a].position));
    }
    // A little beyond the chord: the shader's dot product rounds too.
    out.margin = chord + 1e-4f;
    // Convexity and flatness are the geometry's: the last bound's kind holds for the same
    // object-space mesh, found convex or not, wherever it moved.
    if (previous && previous->mesh == id && previous->positions == mesh.positions && previous->normals == mesh.normals &&
        previous->indices == mesh.indices) {
        out.kind = previous->kind;
        return out;
    }
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (const WorldVertex& v : world) {
        lo = glm::min(lo, v.position);
        hi = glm::max(hi, v.position);
    }
    // Distances below this are "on the plane": float rounding of the vertices, far below a
    // texel or a ray offset (shaders/common/rays.glsl).
    const float tolerance = 1e-5f * std::max(glm::length(hi - lo), 1e-30f);
    bool convex = !planes.empty(), flat = convex;
    for (std::size_t i = 0; i < planes.size() && (convex || flat); ++i)
        for (const WorldVertex& v : world) {
            const float d = glm::dot(glm::vec3(planes[i]), v.position) + planes[i].w;
            if (d > tolerance) convex = false;
            if (std::abs(d) > tolerance) flat = false;
            if (!convex && !flat) break;
        }
    out.kind = flat ? SelfTestBound::Kind::Flat : convex ? SelfTestBound::Kind::Convex : SelfTestBound::Kind::None;
    return out;
}

}  // namespace cubetrace
