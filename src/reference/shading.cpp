#include "reference/shading.h"

#include <algorithm>
#include <cmath>

#include <cubetrace/error.h>

namespace cubetrace {

// Every expression below mirrors shaders/common/shading.glsl term for term; change both or
// neither.

glm::vec3 shadeSurface(glm::vec3 albedo, glm::vec3 n, const DirectionalLight& light, glm::vec3 ambient) {
    const float lambert = std::max(0.0f, glm::dot(n, -glm::normalize(light.direction)));
    return albedo * (ambient + light.color * lambert);
}

glm::vec3 skyRadiance(glm::vec3 dir, const SkyColors& sky) {
    const float y = dir.y / std::max(glm::length(dir), 1e-20f);
    if (y >= 0.0f) return glm::mix(sky.horizon, sky.zenith, std::sqrt(y));
    return glm::mix(sky.horizon, sky.ground, std::min(1.0f, -y * 4.0f));
}

glm::vec3 materialAlbedo(const Material& material, glm::vec4 texel) {
    const glm::vec3 base(material.baseColor);
    return material.texture >= 0 ? base * glm::vec3(texel) : base;
}

float linearToSrgb(float c) {
    c = std::clamp(c, 0.0f, 1.0f);
    // GLSL: mix(c * 12.92, 1.055 * pow(c, 1 / 2.4) - 0.055, step(0.0031308, c)); step() is 1
    // for c >= edge, so the power branch includes the edge itself.
    return c >= 0.0031308f ? 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f : c * 12.92f;
}

glm::vec3 linearToSrgb(glm::vec3 c) { return {linearToSrgb(c.r), linearToSrgb(c.g), linearToSrgb(c.b)}; }

float srgbToLinear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

std::uint8_t unorm8(float c) { return static_cast<std::uint8_t>(std::lround(std::clamp(c, 0.0f, 1.0f) * 255.0f)); }

LinearTexture::LinearTexture(const Texture& texture) : width_(texture.width), height_(texture.height) {
    CT_CHECK(width_ > 0 && height_ > 0 && texture.rgba.size() == std::size_t(width_) * std::size_t(height_) * 4)
        << "texture '" << texture.name << "' is " << width_ << " x " << height_ << " with " << texture.rgba.size()
        << " bytes";
    // 256-entry table: every texel decodes through the same exact formula, once per byte value.
    float decode[256];
    for (int i = 0; i < 256; ++i) decode[i] = srgbToLinear(float(i) / 255.0f);
    texels_.resize(std::size_t(width_) * std::size_t(height_));
    for (std::size_t i = 0; i < texels_.size(); ++i) {
        const std::uint8_t* p = &texture.rgba[4 * i];
        texels_[i] = {decode[p[0]], decode[p[1]], decode[p[2]], float(p[3]) / 255.0f};
    }
}

glm::vec4 LinearTexture::sample(glm::vec2 uv) const {
    CT_DCHECK(width_ > 0 && height_ > 0);
    // Texel i covers [i, i + 1) / size, its centre at (i + 0.5) / size: the four texels around
    // uv * size - 0.5 are blended, their indices wrapped (REPEAT) independently per axis.
    // The period is taken out first (REPEAT has period 1 in uv), so the integer texel index
    // stays in [-1, size] whatever the uv; a non-finite uv samples as 0.
    const auto fraction = [](float t) { return std::isfinite(t) ? t - std::floor(t) : 0.0f; };
    const auto wrap = [](int i, int n) { return i < 0 ? i + n : i >= n ? i - n : i; };
    const float x = fraction(uv.x) * float(width_) - 0.5f, y = fraction(uv.y) * float(height_) - 0.5f;
    const float fx0 = std::floor(x), fy0 = std::floor(y);
    const float ax = x - fx0, ay = y - fy0;
    const int ix = int(fx0), iy = int(fy0);
    const int x0 = wrap(ix, width_), x1 = wrap(ix + 1, width_);
    const int y0 = wrap(iy, height_), y1 = wrap(iy + 1, height_);
    const glm::vec4 top = glm::mix(texel(x0, y0), texel(x1, y0), ax);
    const glm::vec4 bottom = glm::mix(texel(x0, y1), texel(x1, y1), ax);
    return glm::mix(top, bottom, ay);
}

}  // namespace cubetrace
