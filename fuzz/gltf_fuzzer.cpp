// libFuzzer target: glTF 2.0 bytes (GLB when they start with the magic "glTF", else JSON) through
// the loader exactly as cubetrace render --scene file.gltf reads them, then validateScene. A bad
// file must end in cubetrace::Error; anything else (a crash, a sanitizer report, another
// exception, a scene that passes validation yet breaks an invariant) is a bug.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <span>

#include <cubetrace/error.h>
#include <cubetrace/scene.h>

#include "scene/loader_util.h"

namespace {

// No such folder: relative uris (buffers, images) find nothing, so each input is self-contained.
constexpr const char* kPath = "/nonexistent/cubetrace-fuzz/input.gltf";

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
    // The loaders warn on std::cerr; thousands of warnings a second would slow the fuzzer and
    // bury its report. Sanitizer and libFuzzer reports write to fd 2 directly and still show.
    std::cerr.rdbuf(nullptr);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    try {
        const cubetrace::Scene scene = cubetrace::loader::parseGltf(std::span(data, size), binary, kPath);
        cubetrace::validateScene(scene);
        // What the renderer does first with every scene: bounds, world positions, and world
        // normals by the inverse transpose (as src/passes/gpu_scene.cpp does), which must be
        // finite: a NaN normal makes a NaN reflected ray, and Embree aborts on one.
        (void)scene.worldBounds();
        for (const cubetrace::Mesh& mesh : scene.meshes) {
            (void)cubetrace::worldPositions(mesh);
            const glm::mat3 normalFromObject = glm::transpose(glm::inverse(glm::mat3(mesh.worldFromObject)));
            for (const glm::vec3& n : mesh.normals) {
                const glm::vec3 world = glm::normalize(normalFromObject * n);
                if (!std::isfinite(world.x) || !std::isfinite(world.y) || !std::isfinite(world.z)) {
                    std::fprintf(stderr, "invariant broken: mesh '%s' has a non-finite world normal\n", mesh.name.c_str());
                    std::abort();
                }
            }
        }
    } catch (const cubetrace::Error&) {
        // A clear error: the expected answer to a malformed file.
    }
    return 0;
}
