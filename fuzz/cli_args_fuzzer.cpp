// libFuzzer target: the command line's numeric parsers (--size, --camera-pos, --probes) on any
// text. Each must either return values inside its documented range or throw Error(Usage).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>
#include <vector>

#include <cubetrace/error.h>

#include "args.h"

namespace {

[[noreturn]] void broken(const char* what) {
    std::fprintf(stderr, "invariant broken: %s\n", what);
    std::abort();
}

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

template <typename F>
void expectValueOrUsageError(F&& parse) {
    try {
        parse();
    } catch (const cubetrace::Error& e) {
        if (e.kind() != cubetrace::ErrorKind::Usage) broken("a parser threw an Error that is not Usage");
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    namespace cli = cubetrace::cli;
    expectValueOrUsageError([&] {
        const auto [w, h] = cli::parseSize(text, "--size", 8192);
        if (w < 1 || w > 8192 || h < 1 || h > 8192) broken("parseSize returned a side outside 1..8192");
    });
    expectValueOrUsageError([&] {
        if (!finite(cli::parseVec3(text, "--camera-pos"))) broken("parseVec3 returned a non-finite value");
    });
    expectValueOrUsageError([&] {
        const std::vector<glm::vec3> points = cli::parseVec3List(text, "--probes");
        if (points.empty() || points.size() > 1024) broken("parseVec3List returned no points or more than 1024");
        for (const glm::vec3& p : points)
            if (!finite(p)) broken("parseVec3List returned a non-finite value");
    });
    return 0;
}
