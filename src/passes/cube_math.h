// Cube map face conventions on the CPU, matching OpenGL's (4.5 spec, table 8.19) and
// shaders/common/cube.glsl. Used by tests and by CPU-side probe tools.
#pragma once

#include <glm/glm.hpp>

namespace cubetrace {

/// Direction (not normalized) through face coordinates s, t in [0, 1] of face f (+X, -X, +Y,
/// -Y, +Z, -Z); t = 0 is the face's first row in memory.
inline glm::vec3 cubeFaceDirection(int face, float s, float t) {
    const float sc = 2.0f * s - 1.0f, tc = 2.0f * t - 1.0f;
    switch (face) {
        case 0: return {1.0f, -tc, -sc};
        case 1: return {-1.0f, -tc, sc};
        case 2: return {sc, 1.0f, tc};
        case 3: return {sc, -1.0f, -tc};
        case 4: return {sc, -tc, 1.0f};
        default: return {-sc, -tc, -1.0f};
    }
}

}  // namespace cubetrace
