// Probes: cube maps of radiance, true distance and normal + material around points, all in
// cube map arrays (one per channel) so shaders index a probe by a dynamic integer. Baked in
// one layered pass per probe: gl_Layer from the vertex shader picks the face.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include <cubetrace/scene.h>

#include "gl/formats.h"
#include "gl/objects.h"
#include "gl/shader.h"
#include "passes/gpu_scene.h"

namespace cubetrace {

struct Probe {
    glm::vec3 center{0.0f};
    /// Meshes this probe leaves out: mirrors whose closed surface contains the centre (they would
    /// hide everything). The probe never answers for them.
    std::vector<std::size_t> excludedMeshes;
};

/// A probe at each centre, with the mirrors it must leave out: those whose closed surface
/// contains the centre (winding number > 0.5), or every mirror with `excludeAllMirrors` (when
/// the reflection method traces mirrors exactly and the probes answer for the rest).
std::vector<Probe> makeProbes(const Scene& scene, const std::vector<glm::vec3>& centers, bool excludeAllMirrors = false);

/// The cube faces (bit f = face f, OpenGL's order +X, -X, +Y, -Y, +Z, -Z) that anything inside
/// `bounds` can appear in, seen from `center`: conservative, every face for a box around it.
std::uint32_t cubeFacesReached(const Bounds& bounds, glm::vec3 center);

/// Every face of a probe, as a face mask.
inline constexpr std::uint32_t kAllFaces = 0x3Fu;

/// The far plane of a bake: the diagonal of the box around the scene and the probes, so past
/// every point from every probe. The near plane is 1e-5 of it, so geometry that close to a
/// probe centre is the only thing clipped.
float probeFarPlane(const Bounds& sceneBounds, const std::vector<Probe>& probes);
inline constexpr float kProbeNearFraction = 1e-5f;

/// Formats of the probe textures the walks fetch from (ProbeSet::radiance, ::surface; the
/// min/max hierarchy is ProbeHierarchyPass's RGBA32UI, kProbeHierarchyFormat).
inline constexpr GLenum kProbeRadianceFormat = GL_RGBA16F;
inline constexpr GLenum kProbeSurfaceFormat = GL_RG32UI;
/// Bytes one counted probe fetch reads: every surface and radiance texel a walk fetches is 8
/// bytes, a hierarchy cell 16 (its distance bounds and its plane bound), so a ray's probe bytes
/// are 8 x its fetches + 8 x its hierarchy fetches. Checked against the formats here and, for
/// the hierarchy, where the cubetrace methods bind it.
inline constexpr std::uint32_t kProbeTexelBytes = 8;
inline constexpr std::uint32_t kProbeHierarchyTexelBytes = 16;
static_assert(gl::texelBytes(kProbeRadianceFormat) == kProbeTexelBytes && gl::texelBytes(kProbeSurfaceFormat) == kProbeTexelBytes,
              "a probe fetch is counted as kProbeTexelBytes: change both together");

/// Probe textures, layer-major: slice `probeSlice(k, p)` = 6 (k P + p) holds the six faces of
/// depth layer k of probe p (P probes), so one layer of every probe is a contiguous range that
/// a layered framebuffer can render into with gl_Layer = 6 p + f.
struct ProbeSet {
    int size = 0;    ///< face resolution in texels
    int layers = 1;  ///< depth layers per texel: the first `layers` surfaces along its direction
    std::vector<Probe> probes;
    float near = 0.0f, far = 0.0f;
    /// World box around every mesh a bake drew into some face (ProbeBakePass::run; a bake of
    /// some faces only extends it): the probes hold nothing outside it, so a walk ends a ray
    /// that leaves it (contentExit in shaders/common/probe_trace.glsl). Empty before a bake.
    Bounds contents;
    /// RGBA16F cube map array (6 P K faces): radiance of each layer's surface, shaded with the
    /// normal toward C on layer 0 and the mesh's own (outward) normal deeper down, where rays
    /// arrive from the surface's far side; a = material index.
    gl::Texture radiance;
    /// RG32UI 2D array (6 P K layers), what the finest test reads in one fetch: x = the true
    /// distance |P - C| as float bits (+inf: no surface on this layer) and a solid-in-front
    /// flag in the sign bit, y = the packed normal facing C and the facing/mirror flags
    /// (shaders/common/probe_texel.glsl). Layer k + 1's bake peels by reading layer k's.
    gl::Texture surface;
    gl::Texture distance;  ///< R32F cube map array (6 P faces): layer 0's distance, +inf = sky
    gl::Texture depth;     ///< DEPTH_COMPONENT32F 2D array (6 P), visibility while baking a layer
    /// RG32F 2D array (6 P K layers), one atlas of levels >= 1 per slice (hierarchyLevelOrigin):
    /// per cell and layer, (min, max) distance of the layer's reconstructed surface, max negated
    /// where the free-space interval in front of the layer is solid somewhere in the cell; made
    /// by ProbeHierarchyPass for methods that walk it, empty otherwise.
    gl::Texture hierarchy;
    /// The radiance seen as a 2D array (nearest texel fetches of deeper layers), and layer 0's
    /// distance seen as one (what layer 0's pass writes and layer 1's reads).
    gl::Texture radianceLayers, distanceLayers;
    /// Per layer: views of radiance and surface restricted to that layer, and its framebuffer.
    std::vector<gl::Texture> radianceSlices, surfaceSlices;
    std::vector<gl::Framebuffer> framebuffers;

    int probeSlice(int layer, int probe) const { return 6 * (layer * int(probes.size()) + probe); }
    /// The slices (probeSlice + face) of layers [0, layerCount) of every face, or with `faces`,
    /// of the faces set in faces[p] (bit f, one mask per probe): what a pass over the faces just
    /// baked works on.
    std::vector<std::uint32_t> slices(int layerCount, const std::vector<std::uint32_t>* faces) const;
};

/// The probes as the walks read them (ProbeInfo of shaders/common/probe_trace.glsl: centre and
/// far distance, a vec4 each) into `buffer`, reallocated when the count changed.
void uploadProbeInfo(const ProbeSet& probes, gl::Buffer& buffer);

/// The unit normal a surface texel's y packs (common/probe_texel.glsl, unpackProbeNormal; the
/// C++ side, for tests and tools that read probes).
glm::vec3 unpackProbeNormal(std::uint32_t y);

/// A probe texel's surface on one layer, decoded (ProbeBakePass::readSurface).
struct ProbeTexel {
    float distance = 0.0f;  ///< +inf: none
    glm::vec3 normal{0.0f};  ///< unit, facing C
    bool backFacing = false;  ///< the mesh's own normal points away from C
    bool solidInFront = false;  ///< a back face right behind a front face on the layer before
    bool mirror = false;
    /// Layer 0 only, set by ProbeSilhouettePass (shaders/common/probe_texel.glsl): no surface
    /// here, but a neighbour in the face holds one (bit k for the neighbour besideStep(k):
    /// +S, -S, +T, -T), and which of the texel's 4 x 4 sub-samples are covered (bit a + 4 b:
    /// the direction through ((a + 0.5) / 4, (b + 0.5) / 4) of the texel).
    std::uint32_t beside = 0;
    std::uint32_t cover = 0;
    /// Then too: the least distance at which a sub-sample's ray met a surface on no flagged
    /// neighbour's plane, rounded down to 10 bits (probeHiddenCode); +inf: none.
    float hidden = std::numeric_limits<float>::infinity();
    /// And the least depth the flagged neighbours' planes reach over the half of the texel
    /// toward each (what the min/max hierarchy takes for it), rounded down to 23 bits; +inf: none.
    float besideDepth = std::numeric_limits<float>::infinity();
};

class ProbeBakePass {
public:
    explicit ProbeBakePass(const gl::ShaderSources& shaders);
    ProbeSet makeTarget(const Scene& scene, std::vector<Probe> probes, int size, int layers = 1) const;
    /// Bakes every face of every probe, or with `faces`, the faces set in faces[p] (bit f, one
    /// mask per probe), every layer of them; the others keep what they hold. Layer k + 1 is
    /// peeled from behind layer k; a probe whose layer k held nothing anywhere skips the deeper
    /// layers.
    void run(const GpuScene& scene, ProbeSet& probes, const std::vector<std::uint32_t>* faces = nullptr) const;
    /// Layer 0's distances of one face (size * size, row 0 = t = 0 of the face, as GL stores it).
    static std::vector<float> readDistance(const ProbeSet& probes, int probe, int face);
    /// One face of one layer, decoded.
    static std::vector<ProbeTexel> readSurface(const ProbeSet& probes, int probe, int face, int layer);

private:
    gl::Program nearest_;  ///< layer 0: no discard, the depth test before the shader
    gl::Program peel_;     ///< layers 1..: drops what is not behind the layer before
};

}  // namespace cubetrace
