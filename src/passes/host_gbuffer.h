// A host's G-buffer into cubetrace's (Renderer::traceHostFrame): depth, normals and a mirror
// mask the host drew become the world positions, camera-facing normals, mirror flags and ids
// that the reflection methods read (shaders/host_gbuffer.comp.glsl).
#pragma once

#include <cubetrace/renderer.h>

#include "gl/objects.h"
#include "gl/shader.h"
#include "passes/gbuffer.h"
#include "passes/gpu_scene.h"

namespace cubetrace {

class HostGBufferPass {
public:
    explicit HostGBufferPass(const gl::ShaderSources& shaders);
    /// Checks the frame's textures (present, 2D, the target's size; Error(Usage) otherwise) and
    /// fills `target`'s position, normal and ids; the camera uniforms must already be the
    /// host's (GpuScene::uploadCamera). Binds the scene.
    void run(const GpuScene& scene, const HostFrame& frame, GBuffer& target);

private:
    gl::Program program_;
    gl::Buffer meshMaterials_;
    /// Nearest, base level: the host's textures are read whatever their own filters and mip
    /// levels (an integer texture with a mipmap filter and one level is incomplete, reads 0).
    gl::Sampler nearest_;
};

}  // namespace cubetrace
