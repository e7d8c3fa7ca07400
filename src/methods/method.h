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
#include "reference/rays.h"

namespace cubetrace {

/// Where a method writes, per mirror pixel: linear reflected radiance, and the final hit.
struct ReflectionTarget {
    int width = 0, height = 0;
    gl::Texture color;  ///< RGBA16F: linear reflected radiance (attachment 0 / image unit 0)
    gl::Texture hit;    ///< RGBA32F: xyz final hit position, w = RayStatus (attachment 1 / image unit 1)
    gl::Framebuffer framebuffer;
};

ReflectionTarget makeReflectionTarget(int width, int height);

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
    virtual void trace(const FrameInputs& inputs, ReflectionTarget& target) = 0;
};

/// Builds a method by name for a scene (which must outlive it), with the options that concern
/// methods (bounces). Throws Error(Usage) listing the valid names for an unknown one.
std::unique_ptr<ReflectionMethod> makeReflectionMethod(std::string_view name, const gl::ShaderSources& shaders,
                                                       const Scene& scene, const RenderOptions& options);

}  // namespace cubetrace
