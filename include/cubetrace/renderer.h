// One frame of cubetrace: G-buffer, probe bake, the chosen reflection method, compose.
// Renders into whatever OpenGL 4.5 context is current (HeadlessContext, or a window), and
// leaves that context's state as it found it (docs/embedding.md).
#pragma once

#include <array>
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
    /// Its frames trace each path to its end and record, for a path that leaves the scene, the
    /// direction it leaves in (FrameCapture::hit): what `cubetrace glare` reads.
    bool recordsExits = false;
};

/// Every reflection method, in the order the tools list them.
const std::vector<MethodInfo>& reflectionMethods();

/// The method the tools use when none is named: the most accurate one the library has.
inline constexpr std::string_view kDefaultMethod = "cubetrace";

/// Defaults of the probe layers and the automatic placement budget (chosen by measurement:
/// bench/RESULTS.md, "Coverage").
inline constexpr int kDefaultProbeLayers = 3;
inline constexpr int kMaxProbeLayers = 8;
inline constexpr int kDefaultProbeBudget = 4;
inline constexpr int kMaxProbeBudget = 8;

struct RenderOptions {
    int width = 512;
    int height = 512;
    int probeSize = 512;             ///< probe face resolution in texels
    std::string method = std::string(kDefaultMethod);
    std::vector<glm::vec3> probes = {};  ///< probe centres; empty = the placement rule below
    /// Where probes go when `probes` is empty (docs/tracing.md, "Probe placement"): "scene" (the
    /// scene's own probes, glTF probe* nodes, else automatic), "auto"
    /// (automatic, ignoring the scene's probes) or "view" (automatic, scored by the scene
    /// camera's reflected rays instead of every view).
    std::string placement = "scene";
    /// Automatic placement: probes for the whole scene, however many meshes are mirrors.
    int probeBudget = kDefaultProbeBudget;
    /// Depth layers per probe texel: the first `layers` surfaces along the texel's direction,
    /// front and back faces alike (1 = a plain distance cube map).
    int layers = kDefaultProbeLayers;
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
    /// The host's surface shading, GLSL: the text of a function
    ///   vec3 surfaceShading(vec3 albedo, vec3 n, vec3 position, uint material)
    /// that cubetrace then calls wherever it shades a surface (probe radiance, the exact
    /// fallback, `exact`, `planar`, its own frames' compose), so that reflections take the
    /// host's look. View-independent; empty: cubetrace's Lambert (docs/embedding.md).
    std::string surfaceShading = {};
    /// Bake every probe on every frame (what `render` and `bench` measure: the cost of a fully
    /// dynamic scene), or only the probes a change made stale (the viewer on a still scene).
    bool rebakeEveryFrame = true;
    /// Cubemap tracing with self = exact: skip the exact self-test of a ray leaving the scene's
    /// only mirror where that mirror is convex or flat and the ray provably cannot meet it again
    /// (docs/tracing.md, "Cost"). Same answers, fewer bytes; off tests every segment.
    bool selfTestBound = true;
};

/// An 8-bit sRGB RGBA image, row 0 = top row.
struct Image {
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgba;
};

/// Why the probes left a segment unknown: the nearest probe's reason, for the rays that went
/// unresolved or to the exact fallback (docs/tracing.md, "Why a ray is unknown"). The codes
/// are the shaders' PROBE_WHY_* (shaders/common/probe_trace.glsl).
enum class UnknownReason : std::uint8_t {
    None,
    BehindLayers,  ///< behind all K layers: more surfaces along the probe's texel than layers
    Solid,         ///< in an interval the layers show solid (inside a closed solid, as the probe sees it)
    Silhouette,    ///< a hit within a texel of an edge that no neighbouring texel continues
    Precision,     ///< the texel planes place the hit no better than 1 % of the segment's length
    Beside,        ///< beside an edge against the sky, where the sub-samples do not decide
    Hidden,        ///< a surface that no texel centre holds may lie there (the hidden rule)
    Receding,      ///< past the last sample of a surface that may recede into the texel
    FromBehind,    ///< met its surface from behind, and no second probe gave the same answer
    Steps,         ///< the walk's step limit
};
inline constexpr int kUnknownReasons = 10;
/// "behind_layers", "solid", ...: the names of the stats JSON and the `unknown` debug view.
std::string_view unknownReasonName(UnknownReason reason);

/// What a frame's rays did, counted on the GPU over the mirror pixels.
struct RayCounts {
    std::uint64_t mirror = 0;      ///< mirror pixels (= rays)
    std::uint64_t hit = 0;         ///< ended on a surface
    std::uint64_t sky = 0;         ///< ended in the sky
    std::uint64_t unresolved = 0;  ///< no probe could decide and the policy left them so
    std::uint64_t fallback = 0;    ///< the exact fallback resolved part of the path
    std::uint64_t fetches = 0;     ///< texture fetches, all rays (0 for methods that count none)
    std::uint64_t fetchesMax = 0;  ///< the most one ray took
    /// Bytes the rays read, all rays: probe texels and BVH records (docs/accuracy.md, "Bytes
    /// per ray"); empty for methods that count none (envmap, parallax, planar).
    std::optional<std::uint64_t> bytes;
    /// Per probe layer: rays whose last segment a probe answered with a hit on that layer.
    std::vector<std::uint64_t> layerHits;
    /// Per UnknownReason: the rays (unresolved or resolved by the fallback) that the nearest
    /// probe left unknown for it; [None] stays 0.
    std::array<std::uint64_t, kUnknownReasons> unknownReasons{};
    /// Rays the probes answered alone: neither unresolved nor resolved by the exact fallback.
    std::uint64_t probeAnswered() const { return mirror - unresolved - fallback; }
    double share(std::uint64_t n) const { return mirror ? double(n) / double(mirror) : 0.0; }
    /// Mean bytes read per ray; empty where none were counted, 0 for a frame without rays.
    std::optional<double> bytesPerRay() const {
        if (!bytes) return std::nullopt;
        return mirror ? double(*bytes) / double(mirror) : 0.0;
    }
};

struct FrameStats {
    std::string method;
    int width = 0, height = 0, probeSize = 0;
    int layers = 0;          ///< probe depth layers (0 for methods without probes)
    bool countsFetches = false;  ///< whether rays.fetches counts (cubemap tracing) or stays 0
    double probeBytes = 0;   ///< GPU memory of the probe set: every channel, layer and the hierarchy
    std::vector<glm::vec3> probes;
    std::size_t mirrorPixels = 0;
    RayCounts rays;
    std::size_t probesBaked = 0;  ///< probes baked this frame (0 when all were up to date)
    std::size_t facesBaked = 0;   ///< probe faces baked this frame, every layer of each (6 per whole probe)
    /// Per pass, in the order they ran; "bake", "silhouettes" and "hierarchy" only on frames that
    /// baked.
    std::vector<std::pair<std::string, double>> timeMs;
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
    /// method: final hit position, w = status (0 none, 1 hit, 2 sky, 3 unresolved); for sky, the
    /// unit direction the path leaves the scene in (cubetrace* and exact; 0 for the others)
    std::vector<glm::vec4> hit;
    std::vector<glm::vec4> reflection;  ///< method: linear reflected radiance
    /// method: x = texture fetches, y = packed status / probe / bounces, z = bytes read
    /// (src/methods/method.h)
    std::vector<glm::uvec4> info;
    bool countsFetches = false;  ///< whether info.x holds fetch counts
    bool countsBytes = false;    ///< whether info.z holds bytes read
};

/// Probes one frame can use: the walk tries them nearest first with a 32-bit mask of those
/// tried (shaders/common/reflection_path.glsl, MAX_PROBES), and the ray info packs the answering
/// probe in 8 bits.
inline constexpr int kMaxProbes = 32;
static_assert(kMaxProbes <= 32 && kMaxProbes <= 254, "the tried-probes mask and the ray info's probe field");
/// Probe memory a frame may take (radiance, distance, normal, depth and hierarchy of every
/// probe): beyond it the options are refused rather than left to fail in the driver.
inline constexpr double kMaxProbeBytes = 8.0 * 1024 * 1024 * 1024;
/// What `count` probes of `size`² texels per face with `layers` depth layers take on the GPU,
/// in bytes.
double probeBytes(std::size_t count, int size, int layers = 1);

/// Checks option values a user can get wrong; throws Error(Usage) naming the option.
void validateRenderOptions(const RenderOptions& options);

/// A frame the host drew with its own G-buffer (docs/embedding.md): GL texture names in the
/// current context, each RenderOptions::width x height, read at level 0 with texelFetch, GL row
/// order (row 0 at the bottom). The mirror pixels' reflections are traced from them.
struct HostFrame {
    /// Window-space depth in [0, 1] as GL writes it with its default clip control (any depth
    /// or single-channel float format); 1 = nothing drawn there.
    unsigned depthTexture = 0;
    /// Surface normals in rgb, in world space or the view space of `view` (normalSpace): any
    /// float or normalized format, any length, either side (cubetrace faces them toward the eye).
    unsigned normalTexture = 0;
    /// Which pixels are mirrors, as an unsigned-integer texture (R8UI, R16UI, R32UI or wider;
    /// the first channel is read): 0 for none, else the index + 1 of the mirror mesh in the
    /// Scene the renderer was built with (its material gives the reflectance and bounces).
    unsigned mirrorTexture = 0;
    /// The host camera's matrices: world to view, view to clip (GL's default clip control).
    glm::mat4 view{1.0f}, projection{1.0f};
    /// The space normalTexture's normals are in: the world's, or view space (the frame `view`
    /// maps the world into, as deferred renderers often store them).
    enum class NormalSpace { World, View };
    NormalSpace normalSpace = NormalSpace::World;
};

class Renderer {
public:
    /// Builds the GPU scene, the passes and the method. The scene must outlive the renderer.
    Renderer(const Scene& scene, const RenderOptions& options);
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    /// Call after changing the scene's meshes, materials or probes in place: re-uploads the
    /// scene, rebuilds what the method derived from it and re-bakes every probe. Camera changes
    /// need no call.
    void sceneChanged();

    /// Call after moving meshes or changing their vertex data in place (positions, normals, uvs;
    /// the same vertex and index counts and the same indices — otherwise call sceneChanged, which
    /// this also falls back to when the number of meshes, a count, a mesh's material index or whether its material is
    /// a mirror changed; a material's other values need materialsChanged): rewrites their vertices,
    /// refits what the
    /// method derives from the geometry (BVHs, planar's plane, parallax's box), re-places
    /// automatic probes, and marks stale the probes that can see a changed mesh (those that do
    /// not leave it out) or that moved — or every probe, when the far plane (the box around the
    /// scene and the probes) changed. Throws Error(Usage) for a bad index.
    void meshesChanged(const std::vector<std::size_t>& meshes);

    /// Call after changing materials' values in place (base colour, reflectance): re-uploads them
    /// and re-bakes every probe (their radiance holds the colours). Falls back to sceneChanged
    /// when the material count, a material's texture or whether it is a mirror changed.
    void materialsChanged();

    /// New probe centres (empty: RenderOptions::placement decides, within RenderOptions::probeBudget).
    /// Probes that keep their centre keep their bake, unless the count changed (a new set) or
    /// the far plane did; moved and new ones are baked next frame. Throws Error(Usage) for too
    /// many probes or non-finite centres, leaving the probes as they were.
    void setProbes(std::vector<glm::vec3> centers);
    /// Where the probes are now (after automatic placement); empty for methods without probes.
    std::vector<glm::vec3> probeCenters() const;
    /// Marks every probe stale: the next frame bakes them all.
    void invalidateProbes();

    /// New image size (a window was resized): reallocates the per-pixel targets only; programs,
    /// the scene and the probes stay. The image holds no frame until the next render. Throws
    /// Error(Usage) for a size out of range.
    void resize(int width, int height);

    /// Renders one frame and reads the image back; with `capture`, also the G-buffer and the
    /// method's per-pixel results. Bakes probes as RenderOptions::rebakeEveryFrame says.
    Image render(FrameStats* stats = nullptr, FrameCapture* capture = nullptr);
    /// Renders one frame and leaves the image on the GPU (imageFramebuffer): for a window.
    void renderFrame(FrameStats* stats = nullptr, FrameCapture* capture = nullptr);
    /// Traces the reflections of a frame the host drew (HostFrame), baking probes first as
    /// renderFrame does, and composes nothing: reflectionTexture() then holds them. Throws
    /// Error(Usage) for a texture that is missing, of another size than the renderer's, or of
    /// the wrong kind of format (an integer depth or normal texture, a non-integer mirror mask).
    void traceHostFrame(const HostFrame& frame, FrameStats* stats = nullptr);
    /// The last frame's reflections (renderFrame or traceHostFrame): RGBA16F, linear reflected
    /// radiance per mirror pixel, the first mirror's own reflectance not applied (the host
    /// multiplies it in as it shades), 0 elsewhere; GL row order.
    unsigned reflectionTexture() const;
    /// The same pixels' outcome: RGBA32UI, x = texture fetches, y = packed status (bits 0-3:
    /// 0 none, 1 hit, 2 sky, 3 unresolved; docs/embedding.md), z = bytes read.
    unsigned reflectionInfoTexture() const;
    /// The last frame's image, read back (row 0 = top).
    Image readImage() const;
    /// The framebuffer that holds the last frame's image in colour attachment 0: RGBA8,
    /// sRGB-encoded values, GL row order, RenderOptions::width x height. Blit it to a window.
    unsigned imageFramebuffer() const;
    const RenderOptions& options() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace cubetrace
