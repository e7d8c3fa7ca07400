// Reflection rays taken from the G-buffer itself, so the CPU reference and every GPU method
// trace exactly the same rays. shaders/common/rays.glsl is the GLSL side of the same rule.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include <cubetrace/renderer.h>

#include "passes/gbuffer.h"

namespace cubetrace {

/// How a reflection ray ended, per pixel. The values are the STATUS_* codes of
/// shaders/common/rays.glsl, stored in ReflectionTarget::hit.w, so buffers convert by a cast.
enum class RayStatus : std::uint8_t { None = 0, Hit = 1, Sky = 2, Unresolved = 3 };

/// The origin offset along the surface normal, so that a ray does not hit the surface it
/// leaves: 1e-4 of the point's magnitude (at least 1e-4 world units) — about a thousand float
/// ulps of the coordinates, far below any feature the scenes resolve. Same in rays.glsl.
inline float rayOffset(const glm::vec3& p) {
    const glm::vec3 a = glm::abs(p);
    return 1e-4f * std::max(1.0f, std::max(a.x, std::max(a.y, a.z)));
}

struct ReflectionRay {
    glm::vec3 origin;     ///< G-buffer position + rayOffset * normal
    glm::vec3 direction;  ///< reflect(normalize(position - eye), normal), unit length
    std::uint32_t pixel;  ///< y * width + x, GL row order (row 0 = bottom)
    std::uint32_t mesh;   ///< index of the mirror mesh the ray leaves
};

/// One ray per mirror pixel of a G-buffer (GL row order), in pixel order.
inline std::vector<ReflectionRay> reflectionRays(std::span<const glm::vec4> position, std::span<const glm::vec4> normal,
                                                 std::span<const glm::uvec2> ids, const glm::vec3& eye) {
    std::vector<ReflectionRay> rays;
    for (std::size_t i = 0; i < normal.size(); ++i) {
        if (normal[i].w < 0.5f) continue;
        const glm::vec3 p(position[i]), n(normal[i]);
        const glm::vec3 d = glm::reflect(glm::normalize(p - eye), n);
        rays.push_back({p + rayOffset(p) * n, glm::normalize(d), std::uint32_t(i), ids[i].x - 1});
    }
    return rays;
}

inline std::vector<ReflectionRay> reflectionRays(const GBufferData& g, const glm::vec3& eye) {
    return reflectionRays(g.position, g.normal, g.ids, eye);
}

/// The rays of a frame Renderer::render captured, without copying its G-buffer.
inline std::vector<ReflectionRay> reflectionRays(const FrameCapture& capture) {
    return reflectionRays(capture.position, capture.normal, capture.ids, capture.eye);
}

}  // namespace cubetrace
