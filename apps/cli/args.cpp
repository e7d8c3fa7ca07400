#include "args.h"

#include <charconv>
#include <cmath>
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

}  // namespace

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
