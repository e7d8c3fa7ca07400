// One frame of cubetrace: G-buffer, probe bake, the chosen reflection method, compose.
// Renders into whatever OpenGL 4.5 context is current (HeadlessContext, or a window).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <cubetrace/scene.h>

namespace cubetrace {

struct MethodInfo {
    std::string_view name;
    std::string_view description;
};

/// Every reflection method, in the order the tools list them.
const std::vector<MethodInfo>& reflectionMethods();

/// The method the tools use when none is named: the most accurate one the library has.
inline constexpr std::string_view kDefaultMethod = "cubetrace";

struct RenderOptions {
    int width = 512;
    int height = 512;
    int probeSize = 512;             ///< probe face resolution in texels
    std::string method = std::string(kDefaultMethod);
    std::vector<glm::vec3> probes = {};  ///< probe centres; empty = automatic placement
    /// Automatic placement: probes per mirror (docs/tracing.md, "Probe placement").
    int probeCount = 1;
    /// Reflections a path may have, the first mirror's included (methods that bounce).
    int bounces = 3;
    /// Cubemap tracing: how a ray meets the reflector itself — "exact" (its own BVH; the probes
    /// store no mirror) or "probe" (mirror texels in the probes bounce, as in the thesis).
    std::string self = "exact";
    /// Cubemap tracing: what rays no probe can decide get — "exact" (traced through the BVH),
    /// "envmap" (the nearest probe's radiance in the ray's direction) or "flag" (magenta).
    std::string unresolved = "exact";
    /// Cubemap tracing: "fragment" (full-screen pass) or "compute" (compacted ray list).
    std::string path = "fragment";
    /// cubetrace-linear: fixed steps along the ray.
    int steps = 256;
    /// Read shaders from this folder before the embedded copies (hot reload, tests).
    std::optional<std::filesystem::path> shaderDir = std::nullopt;
};

/// An 8-bit sRGB RGBA image, row 0 = top row.
struct Image {
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgba;
};

struct FrameStats {
    std::string method;
    int width = 0, height = 0, probeSize = 0;
    std::vector<glm::vec3> probes;
    std::size_t mirrorPixels = 0;
    std::vector<std::pair<std::string, double>> timeMs;  ///< per pass, in the order they ran
    std::string timing;      ///< "glFinish+steady_clock" (software GL) or "timer_query"
    std::string glRenderer;
};

/// Per-pixel data of a frame, read back for accuracy checks (GL row order: row 0 = bottom).
struct FrameCapture {
    int width = 0, height = 0;
    glm::vec3 eye{0.0f};
    std::vector<glm::vec4> position;    ///< G-buffer: world position, w = covered
    std::vector<glm::vec4> normal;      ///< G-buffer: camera-facing normal, w = 1 on mirrors
    std::vector<glm::uvec2> ids;        ///< G-buffer: mesh index + 1, material index
    std::vector<glm::vec4> hit;         ///< method: final hit position, w = status (0 none, 1 hit, 2 sky, 3 unresolved)
    std::vector<glm::vec4> reflection;  ///< method: linear reflected radiance
    /// method: x = texture fetches, y = packed status / probe / bounces (src/methods/method.h)
    std::vector<glm::uvec2> info;
    bool countsFetches = false;  ///< whether info.x holds fetch counts
};

/// Checks option values a user can get wrong; throws Error(Usage) naming the option.
void validateRenderOptions(const RenderOptions& options);

class Renderer {
public:
    /// Builds the GPU scene, the passes and the method. The scene must outlive the renderer.
    Renderer(const Scene& scene, const RenderOptions& options);
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    /// Call after changing the scene's meshes, materials or probes in place: re-uploads the
    /// scene and rebuilds what the method derived from it. Camera changes need no call.
    void sceneChanged();

    /// Renders one frame (probes are re-baked every frame) and reads the image back; with
    /// `capture`, also the G-buffer and the method's per-pixel results.
    Image render(FrameStats* stats = nullptr, FrameCapture* capture = nullptr);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace cubetrace
