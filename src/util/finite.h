// Whether every component of a glm value is a finite number (no NaN, no infinity): what the
// loaders, the scene's validation and the renderer's checks of host input ask of geometry,
// transforms and cameras.
#pragma once

#include <cmath>

#include <glm/glm.hpp>

namespace cubetrace {

inline bool finite(const glm::vec2& v) { return std::isfinite(v.x) && std::isfinite(v.y); }
inline bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
inline bool finite(const glm::mat4& m) {
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            if (!std::isfinite(m[c][r])) return false;
    return true;
}

}  // namespace cubetrace
