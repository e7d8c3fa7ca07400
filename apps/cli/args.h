// Parsing of the command line's numeric values (--size WxH, --camera-pos x,y,z). Strict: the
// whole text must be numbers, finite, in range; errors are Error(Usage) naming the flag.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

namespace cubetrace::cli {

/// "WxH" with 1 <= W, H <= maxSide.
std::pair<int, int> parseSize(std::string_view text, std::string_view flag, int maxSide);

/// "x,y,z", finite floats.
glm::vec3 parseVec3(std::string_view text, std::string_view flag);

/// "x,y,z;x,y,z;..." — one or more points.
std::vector<glm::vec3> parseVec3List(std::string_view text, std::string_view flag);

}  // namespace cubetrace::cli
