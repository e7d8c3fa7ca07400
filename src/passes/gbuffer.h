// G-buffer pass: what the camera sees, per pixel. Mirror pixels become the rays that every
// reflection method and the reference trace.
#pragma once

#include <vector>

#include "gl/objects.h"
#include "gl/shader.h"
#include "passes/gpu_scene.h"

namespace cubetrace {

struct GBuffer {
    int width = 0, height = 0;
    gl::Texture position;  ///< RGBA32F: world position, w = 1 where covered
    gl::Texture normal;    ///< RGBA32F: unit normal facing the camera, w = 1 on mirrors (2 where it was turned toward it)
    gl::Texture albedo;    ///< RGBA16F: linear albedo
    gl::Texture ids;       ///< RG32UI: mesh index + 1 (0 = background), material index
    gl::Texture depth;     ///< DEPTH_COMPONENT32F
    gl::Framebuffer framebuffer;
    /// The last frame's positions were rebuilt from a host's depth (traceHostFrame), which rounds
    /// far more than the rasterizer's interpolation: no self-test cells (methods/self_test_bound.h).
    bool positionsFromDepth = false;
};

/// Per-pixel readback of the G-buffer (row 0 = bottom row, as GL stores it).
struct GBufferData {
    int width = 0, height = 0;
    std::vector<glm::vec4> position, normal;
    std::vector<glm::uvec2> ids;
    std::size_t mirrorPixels() const;
};

class GBufferPass {
public:
    explicit GBufferPass(const gl::ShaderSources& shaders);
    GBuffer makeTarget(int width, int height) const;
    void run(const GpuScene& scene, GBuffer& target) const;
    static GBufferData read(const GBuffer& gbuffer);

private:
    gl::Program program_;
};

}  // namespace cubetrace
