// libFuzzer target: OBJ text, optionally followed by a NUL byte and the text of an MTL that
// every mtllib line of the OBJ gets, through the loader as cubetrace render --scene file.obj
// reads them, then validateScene. A bad file must end in cubetrace::Error; anything else is a bug.
#include <cstdint>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>

#include <cubetrace/error.h>
#include <cubetrace/scene.h>

#include "scene/loader_util.h"

namespace {

// No such folder: map_Kd textures find nothing, so each input is self-contained.
constexpr const char* kPath = "/nonexistent/cubetrace-fuzz/input.obj";

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
    // The loaders warn on std::cerr; thousands of warnings a second would slow the fuzzer and
    // bury its report. Sanitizer and libFuzzer reports write to fd 2 directly and still show.
    std::cerr.rdbuf(nullptr);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view input(reinterpret_cast<const char*>(data), size);
    const std::size_t split = input.find('\0');
    std::istringstream obj{std::string(input.substr(0, split))};
    const bool haveMtl = split != std::string_view::npos;
    const std::string mtlText = haveMtl ? std::string(input.substr(split + 1)) : std::string();
    const cubetrace::loader::MtlSource mtl = [&](const std::string&, std::string& why) -> std::unique_ptr<std::istream> {
        if (!haveMtl) {
            why = "no MTL in this input";
            return nullptr;
        }
        return std::make_unique<std::istringstream>(mtlText);
    };
    try {
        const cubetrace::Scene scene = cubetrace::loader::parseObj(obj, mtl, kPath);
        cubetrace::validateScene(scene);
        (void)scene.worldBounds();
    } catch (const cubetrace::Error&) {
        // A clear error: the expected answer to a malformed file.
    }
    return 0;
}
