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

/// A sun position in degrees (cubetrace glare): azimuth from +Z toward +X, elevation above the
/// horizontal plane.
struct SunAngles {
    double azimuth = 0.0, elevation = 0.0;
    bool operator==(const SunAngles&) const = default;
};

/// "az,el": elevation in [-90, 90].
SunAngles parseSunAngles(std::string_view text, std::string_view flag);

/// "az0:az1:step,el0:el1:step": every azimuth and elevation of the two ranges (ends included,
/// step > 0), azimuth-major. An azimuth range of 360 degrees or more stops short of repeating
/// its start (0:360:10 is 0..350). At most 100000 positions.
std::vector<SunAngles> parseSunSweep(std::string_view text, std::string_view flag);

/// A file of points, one "x,y,z" per line; blank lines and lines starting with # are skipped.
/// Throws Error(Input) naming the file and line.
std::vector<glm::vec3> readPointsFile(const std::string& path, std::string_view flag);

}  // namespace cubetrace::cli
