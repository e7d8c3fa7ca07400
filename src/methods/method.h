// The interface every reflection method implements: rays from the G-buffer's mirror pixels
// in, per-pixel reflected radiance out. The renderer, the benchmark and the viewer switch
// methods through it and compare them on the same rays.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <cubetrace/renderer.h>

#include "gl/objects.h"
#include "gl/shader.h"
#include "passes/gbuffer.h"
#include "passes/gpu_scene.h"
#include "passes/probes.h"
#include "passes/reflection_target.h"
#include "reference/rays.h"

namespace cubetrace {

struct FrameInputs {
    const GpuScene& scene;
    const GBuffer& gbuffer;
    const ProbeSet* probes;  ///< null for methods that need none
};

class ReflectionMethod {
public:
    virtual ~ReflectionMethod() = default;
    virtual std::string_view name() const = 0;
    /// Whether the renderer must bake probes before trace().
    virtual bool usesProbes() const = 0;
    /// Whether the method traces every depth layer of the probes (RenderOptions::layers);
    /// the others get single-layer probes.
    virtual bool tracesProbeLayers() const { return false; }
    /// Whether the probes must leave out every mirror (the method traces mirrors exactly),
    /// rather than only mirrors that contain the probe centre.
    virtual bool probesExcludeMirrors() const { return false; }
    /// Whether the method walks the probes' min/max hierarchy (built after the bake).
    virtual bool usesHierarchy() const { return false; }
    /// Whether the method counts texture fetches per ray in ReflectionTarget::info.x.
    virtual bool countsFetches() const { return false; }
    /// Whether the method counts the bytes each ray reads in ReflectionTarget::info.z (the
    /// others leave 0 there, which means "not counted", not "read nothing").
    virtual bool countsBytes() const { return false; }
    virtual void trace(const FrameInputs& inputs, ReflectionTarget& target) = 0;
    /// The faces set in faces[p] (all of them for null) of the probes were just baked: adds what
    /// the method derives from them before the hierarchy is built (the renderer times it as the
    /// pass "silhouettes"). Whether it does anything: refinesProbes().
    virtual void probesBaked(const GpuScene& scene, ProbeSet& probes, const std::vector<std::uint32_t>* faces) {
        (void)scene;
        (void)probes;
        (void)faces;
    }
    virtual bool refinesProbes() const { return false; }
    /// (Re)builds what the method derives from the scene's content (BVHs, texture arrays),
    /// keeping its compiled programs. Called once by the registry and on Renderer::sceneChanged.
    virtual void prepare(const Scene& scene) { (void)scene; }
    /// Meshes moved or changed their vertices in place (Renderer::meshesChanged): refits what
    /// depends on the geometry. The default redoes all of prepare().
    virtual void meshesChanged(const Scene& scene, const std::vector<std::size_t>& meshes) {
        (void)meshes;
        prepare(scene);
    }
};

/// Builds a method by name for a scene (which must outlive it), with the options that concern
/// methods (bounces). Throws Error(Usage) listing the valid names for an unknown one.
std::unique_ptr<ReflectionMethod> makeReflectionMethod(std::string_view name, const gl::ShaderSources& shaders,
                                                       const Scene& scene, const RenderOptions& options);

}  // namespace cubetrace
