#include "methods/self_test_bound.h"

#include <algorithm>
#include <cmath>

namespace cubetrace {

namespace {

// The largest chord between a face normal (oriented like its vertex normals) and one of its
// vertex normals, in world space; the face planes with it when `planes` is given. +inf when a
// vertex normal points away from its face.
float normalChord(const Mesh& mesh, std::vector<glm::vec3>& p, std::vector<glm::vec4>* planes) {
    std::vector<glm::vec3> n(mesh.normals.size());
    const glm::mat3 normalFromObject = glm::transpose(glm::inverse(glm::mat3(mesh.worldFromObject)));
    for (std::size_t i = 0; i < p.size(); ++i) p[i] = glm::vec3(mesh.worldFromObject * glm::vec4(mesh.positions[i], 1.0f));
    for (std::size_t i = 0; i < n.size(); ++i) n[i] = glm::normalize(normalFromObject * mesh.normals[i]);
    float chord = 0.0f;
    for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
        const std::uint32_t a = mesh.indices[3 * t], b = mesh.indices[3 * t + 1], c = mesh.indices[3 * t + 2];
        glm::vec3 f = glm::cross(p[b] - p[a], p[c] - p[a]);
        const float area2 = glm::length(f);
        if (!(area2 > 0.0f)) continue;  // degenerate: no plane, no pixel of its own
        f /= area2;
        if (glm::dot(f, n[a] + n[b] + n[c]) < 0.0f) f = -f;
        for (std::uint32_t v : {a, b, c}) chord = std::max(chord, glm::length(n[v] - f));
        if (planes) planes->emplace_back(f, -glm::dot(f, p[a]));
    }
    return chord;
}

}  // namespace

SelfTestBound selfTestBound(const Scene& scene, const std::vector<std::size_t>& mirrors, const SelfTestBound* previous) {
    if (mirrors.size() != 1) return {};
    const std::size_t id = mirrors.front();
    const Mesh& mesh = scene.meshes[id];
    const std::size_t triangles = mesh.triangleCount();
    if (triangles == 0 || double(triangles) * double(mesh.positions.size()) > kSelfTestBoundMaxWork) return {};
    SelfTestBound out{.mesh = id, .positions = mesh.positions, .normals = mesh.normals, .indices = mesh.indices};
    // World space, as the G-buffer and the BVH see the mesh (normals by the inverse transpose).
    std::vector<glm::vec3> p(mesh.positions.size());
    const bool same = previous && previous->mesh == id && previous->positions == mesh.positions && previous->normals == mesh.normals &&
                      previous->indices == mesh.indices;
    std::vector<glm::vec4> planes;
    const float chord = normalChord(mesh, p, same ? nullptr : &planes);
    // A little beyond the chord: the shader's dot product rounds too.
    out.margin = chord + 1e-4f;
    if (!(chord < 1.0f)) return {};  // normals that far off a face: nothing to gain
    if (same) {
        out.kind = previous->kind;
        return out;
    }
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (const glm::vec3& v : p) {
        lo = glm::min(lo, v);
        hi = glm::max(hi, v);
    }
    // Distances below this are "on the plane": float rounding of the vertices, far below a
    // texel or a ray offset (shaders/common/rays.glsl).
    const float tolerance = 1e-5f * std::max(glm::length(hi - lo), 1e-30f);
    bool convex = !planes.empty(), flat = convex;
    for (const glm::vec4& plane : planes) {
        for (const glm::vec3& v : p) {
            const float d = glm::dot(glm::vec3(plane), v) + plane.w;
            if (d > tolerance) convex = false;
            if (std::abs(d) > tolerance) flat = false;
            if (!convex && !flat) return {};
        }
    }
    out.kind = flat ? SelfTestBound::Kind::Flat : convex ? SelfTestBound::Kind::Convex : SelfTestBound::Kind::None;
    return out;
}

}  // namespace cubetrace
