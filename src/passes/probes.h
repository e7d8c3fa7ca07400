// Probes: cube maps of radiance, true distance and normal + material around points, all in
// cube map arrays (one per channel) so shaders index a probe by a dynamic integer. Baked in
// one layered pass per probe: gl_Layer from the vertex shader picks the face.
#pragma once

#include <vector>

#include <cubetrace/scene.h>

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

/// Probe centres for a scene: the scene's own (built-in default or glTF probe* nodes), else one
/// per mirror at the centre of its world bounds.
std::vector<glm::vec3> defaultProbeCenters(const Scene& scene);

/// A probe at each centre, with the mirrors it must leave out: those whose closed surface
/// contains the centre (winding number > 0.5), or every mirror with `excludeAllMirrors` (when
/// the reflection method traces mirrors exactly and the probes answer for the rest).
std::vector<Probe> makeProbes(const Scene& scene, const std::vector<glm::vec3>& centers, bool excludeAllMirrors = false);

/// The far plane of a bake: the diagonal of the box around the scene and the probes, so past
/// every point from every probe. The near plane is 1e-5 of it, so geometry that close to a
/// probe centre is the only thing clipped.
float probeFarPlane(const Bounds& sceneBounds, const std::vector<Probe>& probes);
inline constexpr float kProbeNearFraction = 1e-5f;

struct ProbeSet {
    int size = 0;  ///< face resolution in texels
    std::vector<Probe> probes;
    float near = 0.0f, far = 0.0f;
    gl::Texture radiance;  ///< RGBA16F cube map array: shaded radiance
    gl::Texture distance;  ///< R32F cube map array: |P - C|, +inf = sky
    gl::Texture normal;    ///< RGBA16F cube map array: unit normal facing C, w = material index
    gl::Texture depth;     ///< DEPTH_COMPONENT32F cube map array, for visibility while baking
    /// RG32F 2D array (layer 6 p + f), full mip chain: (min, max) distance per cell; made by
    /// ProbeHierarchyPass for methods that walk it, empty otherwise.
    gl::Texture hierarchy;
    /// distance and normal seen as 2D arrays (layer 6 p + f), for passes that address a face
    /// as a layer (the hierarchy, the trace). Made with the set, so no pass keeps a stale view.
    gl::Texture distanceLayers, normalLayers;
    gl::Framebuffer framebuffer;
};

class ProbeBakePass {
public:
    explicit ProbeBakePass(const gl::ShaderSources& shaders);
    ProbeSet makeTarget(const Scene& scene, std::vector<Probe> probes, int size) const;
    /// Bakes every probe, or with `only`, the probes i with only[i] (one flag per probe); the
    /// others keep what they hold.
    void run(const GpuScene& scene, ProbeSet& probes, const std::vector<bool>* only = nullptr) const;
    /// Distances of one face (size * size, row 0 = t = 0 of the face, as GL stores it).
    static std::vector<float> readDistance(const ProbeSet& probes, int probe, int face);

private:
    gl::Program program_;
};

}  // namespace cubetrace
