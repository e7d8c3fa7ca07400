// The C++ twin of shaders/common/shading.glsl: the one shading formula of cubetrace, the sky,
// material albedo and the sRGB transfer functions, for the CPU reference. The formula itself is
// documented once, in the GLSL header; these functions evaluate exactly the same expressions
// (same operation order, same constants), and tests/reference_test.cpp checks them against
// hand-computed values.
//
// Texture sampling. The GPU samples base colour textures with LINEAR_MIPMAP_LINEAR + REPEAT
// from SRGB8_ALPHA8 textures (src/passes/gpu_scene.cpp), choosing the mip level from the
// screen-space footprint of the pixel. A reflected ray has no such footprint, so the reference
// samples **mip level 0, bilinearly**, with REPEAT wrap, texel centres at (i + 0.5) / width, and
// decodes sRGB to linear *before* filtering, as GL does for sRGB textures. GPU passes whose
// output must match the reference texel for texel (the probe bake, the `exact` method) are
// expected to sample with textureLod(..., 0.0). Remaining differences are the GPU's reduced
// filter-weight precision (8 bits of sub-texel position on current hardware), far below one
// 8-bit output step.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include <cubetrace/scene.h>

#include "passes/gpu_scene.h"  // SkyColors

namespace cubetrace {

/// shadeSurface() of shading.glsl (the formula and why it is view-independent: see there).
/// `n` is the unit shading normal facing the viewer (or the probe). The light direction is
/// normalised here, as GpuScene normalises it when it uploads the lighting block.
glm::vec3 shadeSurface(glm::vec3 albedo, glm::vec3 n, const DirectionalLight& light, glm::vec3 ambient);

/// skyRadiance() of shading.glsl: radiance arriving from direction `dir` (any length > 0).
glm::vec3 skyRadiance(glm::vec3 dir, const SkyColors& sky = {});

/// materialAlbedo() of shading.glsl: baseColor.rgb, times the texel when the material has a
/// texture. `texel` is the linear (decoded, filtered) texture value.
glm::vec3 materialAlbedo(const Material& material, glm::vec4 texel);

/// linearToSrgb() of shading.glsl, per channel, input clamped to [0, 1].
float linearToSrgb(float c);
glm::vec3 linearToSrgb(glm::vec3 c);

/// The inverse transfer function (IEC 61966-2-1), what GL applies to SRGB8_ALPHA8 texels.
float srgbToLinear(float c);

/// A [0, 1] value as an 8-bit unorm, rounded to nearest: how GL stores a fragment output into
/// an RGBA8 attachment (the spec's conversion from floating-point to normalized fixed-point).
std::uint8_t unorm8(float c);

/// A scene texture decoded once to linear RGBA floats (RGB through srgbToLinear, alpha / 255),
/// so that sampling filters linear values as GL does for SRGB8_ALPHA8.
class LinearTexture {
public:
    LinearTexture() = default;
    explicit LinearTexture(const Texture& texture);

    int width() const { return width_; }
    int height() const { return height_; }
    /// The decoded texel in column x, row y (row 0 = the image's top row = texture t = 0).
    glm::vec4 texel(int x, int y) const { return texels_[std::size_t(y) * std::size_t(width_) + std::size_t(x)]; }

    /// Bilinear sample of level 0 at (u, v) with REPEAT wrap (v = 0 is the top row).
    glm::vec4 sample(glm::vec2 uv) const;

private:
    int width_ = 0, height_ = 0;
    std::vector<glm::vec4> texels_;
};

}  // namespace cubetrace
