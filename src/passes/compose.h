// Compose pass: the final sRGB image from the G-buffer and a method's reflection.
#pragma once

#include <cstdint>
#include <vector>

#include "gl/objects.h"
#include "gl/shader.h"
#include "passes/reflection_target.h"
#include "passes/gbuffer.h"
#include "passes/gpu_scene.h"

namespace cubetrace {

struct ComposeTarget {
    int width = 0, height = 0;
    gl::Texture color;  ///< RGBA8, sRGB-encoded values
    gl::Framebuffer framebuffer;
};

class ComposePass {
public:
    explicit ComposePass(const gl::ShaderSources& shaders);
    ComposeTarget makeTarget(int width, int height) const;
    void run(const GpuScene& scene, const GBuffer& gbuffer, const ReflectionTarget& reflection, ComposeTarget& target) const;
    /// RGBA8 pixels, row 0 = top row (flipped from GL's bottom-up order), for image files.
    static std::vector<std::uint8_t> readTopDown(const ComposeTarget& target);

private:
    gl::Program program_;
    gl::VertexArray emptyVao_;
};

}  // namespace cubetrace
