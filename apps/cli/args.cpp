#include "args.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <string>

#include <cubetrace/error.h>

namespace cubetrace::cli {

namespace {

std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
    return s;
}

[[noreturn]] void fail(std::string_view flag, std::string_view text, std::string_view why) {
    throw Error(ErrorKind::Usage, std::string(flag) + " '" + std::string(text) + "': " + std::string(why));
}

float parseFloat(std::string_view part, std::string_view flag, std::string_view whole) {
    part = trim(part);
    if (!part.empty() && part.front() == '+') part.remove_prefix(1);
    float v = 0.0f;
    const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), v);
    if (part.empty() || ec != std::errc() || end != part.data() + part.size()) fail(flag, whole, "expected numbers like 1.5,-2,0");
    if (!std::isfinite(v)) fail(flag, whole, "numbers must be finite");
    return v;
}

double parseDouble(std::string_view part, std::string_view flag, std::string_view whole, std::string_view example) {
    part = trim(part);
    if (!part.empty() && part.front() == '+') part.remove_prefix(1);
    double v = 0.0;
    const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), v);
    if (part.empty() || ec != std::errc() || end != part.data() + part.size())
        fail(flag, whole, "expected numbers like " + std::string(example));
    if (!std::isfinite(v)) fail(flag, whole, "numbers must be finite");
    return v;
}

// "lo:hi:step" of a sweep, every value from lo to hi (included, within a millionth of a step).
std::vector<double> parseRange(std::string_view part, std::string_view flag, std::string_view whole, bool wrap) {
    constexpr std::string_view kExample = "0:360:10,0:90:5";
    const std::size_t a = part.find(':'), b = a == std::string_view::npos ? a : part.find(':', a + 1);
    if (b == std::string_view::npos || part.find(':', b + 1) != std::string_view::npos)
        fail(flag, whole, "expected az0:az1:step,el0:el1:step, e.g. " + std::string(kExample));
    const double lo = parseDouble(part.substr(0, a), flag, whole, kExample);
    const double hi = parseDouble(part.substr(a + 1, b - a - 1), flag, whole, kExample);
    const double step = parseDouble(part.substr(b + 1), flag, whole, kExample);
    if (!(step > 0.0)) fail(flag, whole, "steps must be > 0");
    if (hi < lo) fail(flag, whole, "each range must run from low to high");
    // A full turn of azimuth ends where it began: leave out the repeat.
    const double end = wrap && hi - lo >= 360.0 - 1e-9 ? lo + 360.0 - 1e-6 * step : hi + 1e-6 * step;
    std::vector<double> out;
    for (long i = 0; lo + double(i) * step <= end; ++i) {
        if (out.size() >= 100000) fail(flag, whole, "at most 100000 sun positions");
        out.push_back(lo + double(i) * step);
    }
    return out;
}

}  // namespace

SunAngles parseSunAngles(std::string_view text, std::string_view flag) {
    const std::size_t comma = text.find(',');
    if (comma == std::string_view::npos || text.find(',', comma + 1) != std::string_view::npos)
        fail(flag, text, "expected azimuth,elevation in degrees, e.g. 120,35");
    const SunAngles out{parseDouble(text.substr(0, comma), flag, text, "120,35"),
                        parseDouble(text.substr(comma + 1), flag, text, "120,35")};
    if (out.elevation < -90.0 || out.elevation > 90.0) fail(flag, text, "elevation must be in -90..90");
    return out;
}

std::vector<SunAngles> parseSunSweep(std::string_view text, std::string_view flag) {
    const std::size_t comma = text.find(',');
    if (comma == std::string_view::npos || text.find(',', comma + 1) != std::string_view::npos)
        fail(flag, text, "expected az0:az1:step,el0:el1:step, e.g. 0:360:10,0:90:5");
    const std::vector<double> azimuths = parseRange(text.substr(0, comma), flag, text, true);
    const std::vector<double> elevations = parseRange(text.substr(comma + 1), flag, text, false);
    if (elevations.front() < -90.0 || elevations.back() > 90.0 + 1e-9) fail(flag, text, "elevations must be in -90..90");
    if (azimuths.size() * elevations.size() > 100000) fail(flag, text, "at most 100000 sun positions");
    std::vector<SunAngles> out;
    for (const double az : azimuths)
        for (const double el : elevations) out.push_back({az, std::min(el, 90.0)});
    return out;
}

std::vector<glm::vec3> readPointsFile(const std::string& path, std::string_view flag) {
    std::ifstream in(path);
    if (!in) throw Error(ErrorKind::Input, std::string(flag) + " " + path + ": cannot open the file");
    std::vector<glm::vec3> out;
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
        const std::string_view t = trim(line);
        if (t.empty() || t.front() == '#') continue;
        try {
            out.push_back(parseVec3(t, flag));
        } catch (const Error& e) {
            throw Error(ErrorKind::Input, path + ":" + std::to_string(number) + ": " + e.what());
        }
        if (out.size() > 1024) throw Error(ErrorKind::Input, path + ": at most 1024 points");
    }
    if (out.empty()) throw Error(ErrorKind::Input, std::string(flag) + " " + path + ": no points (one x,y,z per line)");
    return out;
}

std::pair<int, int> parseSize(std::string_view text, std::string_view flag, int maxSide) {
    const std::size_t x = text.find_first_of("xX");
    if (x == std::string_view::npos) fail(flag, text, "expected WIDTHxHEIGHT, e.g. 512x512");
    int v[2] = {0, 0};
    const std::string_view parts[2] = {trim(text.substr(0, x)), trim(text.substr(x + 1))};
    for (int i = 0; i < 2; ++i) {
        const auto [end, ec] = std::from_chars(parts[i].data(), parts[i].data() + parts[i].size(), v[i]);
        if (parts[i].empty() || ec != std::errc() || end != parts[i].data() + parts[i].size())
            fail(flag, text, "expected WIDTHxHEIGHT, e.g. 512x512");
        if (v[i] < 1 || v[i] > maxSide) fail(flag, text, "each side must be 1.." + std::to_string(maxSide));
    }
    return {v[0], v[1]};
}

glm::vec3 parseVec3(std::string_view text, std::string_view flag) {
    glm::vec3 out(0.0f);
    std::string_view rest = text;
    for (int i = 0; i < 3; ++i) {
        const std::size_t comma = rest.find(',');
        if ((i < 2) != (comma != std::string_view::npos)) fail(flag, text, "expected three numbers x,y,z");
        out[i] = parseFloat(rest.substr(0, comma), flag, text);
        rest = comma == std::string_view::npos ? std::string_view() : rest.substr(comma + 1);
    }
    return out;
}

std::vector<glm::vec3> parseVec3List(std::string_view text, std::string_view flag) {
    std::vector<glm::vec3> out;
    std::size_t start = 0;
    while (true) {
        // Checked before adding: the 1025th point is refused, not kept.
        if (out.size() == 1024) fail(flag, text, "at most 1024 points");
        const std::size_t semi = text.find(';', start);
        out.push_back(parseVec3(text.substr(start, semi == std::string_view::npos ? semi : semi - start), flag));
        if (semi == std::string_view::npos) break;
        start = semi + 1;
    }
    return out;
}

}  // namespace cubetrace::cli
