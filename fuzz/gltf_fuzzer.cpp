// libFuzzer target: glTF 2.0 bytes (GLB when they start with the magic "glTF", else JSON) through
// the loader exactly as cubetrace render --scene file.gltf reads them, then validateScene. A bad
// file must end in cubetrace::Error; anything else (a crash, a sanitizer report, another
// exception, a scene that passes validation yet breaks an invariant) is a bug.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <span>

#include <cubetrace/error.h>
#include <cubetrace/scene.h>

#include "scene/loader_util.h"

namespace {

// No such folder: relative uris (buffers, images) find nothing, so each input is self-contained.
constexpr const char* kPath = "/nonexistent/cubetrace-fuzz/input.gltf";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    try {
        const cubetrace::Scene scene = cubetrace::loader::parseGltf(std::span(data, size), binary, kPath);
        cubetrace::validateScene(scene);
        // What the renderer does first with every scene: bounds and per-mesh world positions.
        (void)scene.worldBounds();
        for (const cubetrace::Mesh& mesh : scene.meshes) (void)cubetrace::worldPositions(mesh);
    } catch (const cubetrace::Error&) {
        // A clear error: the expected answer to a malformed file.
    }
    return 0;
}
