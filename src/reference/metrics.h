// Accuracy figures of a reflection method against the reference, over mirror pixels: hit
// accuracy, false hits and unresolved share per ray; MAE, PSNR and SSIM per image; and an
// error heatmap to see where a method goes wrong.
//
// Hit tolerance. A method's final hit counts as correct when it lies within `tolerance` times
// the reference ray length of the reference hit. The ray length is |p_ref - o|, o being the
// origin of the reference path's *final segment*: the ray's own origin for a single reflection,
// the last mirror bounce point for a multi-bounce path — the error of a hit found on the last
// segment scales with that segment's length, not with the length of the whole path.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include <cubetrace/renderer.h>

#include "reference/embree_tracer.h"
#include "reference/rays.h"

namespace cubetrace {

/// What a reflection method reported for one ray (read back from its per-pixel buffers).
struct MethodRayResult {
    TraceStatus status = TraceStatus::None;
    glm::vec3 position{0.0f};  ///< final hit point; meaningful for Hit only
    /// Extra mirror bounces after the G-buffer mirror, as ReferenceHit::bounces, or -1 when the
    /// method does not report them. Every segment but the last ends on a mirror (a path ends at
    /// its first sky, unresolved or diffuse answer), so the per-bounce statuses of a path are
    /// exactly (bounces, final status): agreeing on both is agreeing at every bounce.
    int bounces = -1;
};

struct HitMetricsOptions {
    float tolerance = 0.01f;         ///< of the reference ray length: `hit accuracy`, false hits
    float strictTolerance = 0.001f;  ///< of the reference ray length: `hit accuracy strict`
};

/// Counts over all rays given, and the same as shares of them (0 when there are no rays).
struct HitMetrics {
    std::size_t rays = 0;
    /// Status agrees at every bounce (final status, and bounces where the method reports them)
    /// and, when that status is Hit, the hit is within tolerance. Rays that both call Sky are
    /// correct: an open scene can then still reach 100 %.
    std::size_t accurate = 0;
    std::size_t accurateStrict = 0;  ///< the same within strictTolerance
    /// The method says Hit, but the reference says Sky or hit farther than `tolerance` away:
    /// a wrong surface shown as if it were right, the worst failure.
    std::size_t falseHits = 0;
    std::size_t unresolved = 0;  ///< the method says Unresolved
    /// The method says Sky where the reference hit something (a missed surface).
    std::size_t missedHits = 0;
    double hitAccuracy = 0.0, hitAccuracyStrict = 0.0, falseHitShare = 0.0, unresolvedShare = 0.0, missedHitShare = 0.0;
    /// Relative hit error |p - p_ref| / ray length over rays both call Hit: mean and maximum.
    double meanRelativeError = 0.0, maxRelativeError = 0.0;
};

/// method[i] and reference[i] belong to the same ray.
HitMetrics computeHitMetrics(std::span<const MethodRayResult> method, std::span<const ReferenceHit> reference,
                             const HitMetricsOptions& options = {});

/// |p_method - p_ref| / |p_ref - origin of the final reference segment|, for a ray both call
/// Hit; +inf otherwise.
double relativeHitError(const MethodRayResult& method, const ReferenceHit& reference);

/// Colour error between two images of the same size over the pixels of a mask.
struct ImageMetrics {
    std::size_t pixels = 0;            ///< pixels in the mask
    double mae = 0.0;                  ///< mean |a - b| over pixels and R, G, B, in [0, 255] units
    std::array<double, 3> maeRgb{};    ///< the same per channel
    double mse = 0.0;                  ///< mean squared error over pixels and R, G, B
    double psnr = 0.0;                 ///< 10 log10(255^2 / mse) dB; +inf for identical images
    double ssim = 1.0;                 ///< see ssim()
};

/// MAE, PSNR and SSIM of `a` against `b` on the 8-bit sRGB values as stored (alpha ignored:
/// renders are opaque). `mask` has width * height bytes in image row order (row 0 = top),
/// non-zero = counted; an empty mask counts every pixel. Throws Error(Input) when the images
/// differ in size.
ImageMetrics compareImages(const Image& a, const Image& b, std::span<const std::uint8_t> mask = {});

/// SSIM of Wang, Bovik, Sheikh and Simoncelli (IEEE TIP 2004) from its definition: local
/// means, variances and covariance under an 11 x 11 Gaussian window (sigma 1.5), K1 = 0.01,
/// K2 = 0.03, L = 255, on luma Y = 0.299 R + 0.587 G + 0.114 B of the sRGB values (the
/// grey-level image of the paper), averaged over the mask pixels. Each window is restricted to
/// mask pixels inside the image and its weights renormalised, so pixels outside the mask never
/// affect the score; with a full mask and away from the borders this is the paper's SSIM.
/// Symmetric in a and b; 1 for identical images.
double ssim(const Image& a, const Image& b, std::span<const std::uint8_t> mask = {});

/// The mask of the rays' pixels (image row order, row 0 = top; ray pixels are GL order).
std::vector<std::uint8_t> rayMask(int width, int height, std::span<const ReflectionRay> rays);

struct HeatmapOptions {
    float fullScale = 0.01f;  ///< relative error shown brightest (and everything above it)
    float decades = 3.0f;     ///< the ramp is logarithmic over [fullScale / 10^decades, fullScale]
};

/// Per-pixel hit error of a method against the reference (RGBA8, row 0 = top). Mirror pixels
/// where both hit: relative error on a logarithmic black → red → yellow → white ramp, so 0.1 %
/// and 0.001 % are told apart (white = fullScale or worse). Both sky: dark blue. Status or
/// bounce count disagrees, or the method hit where the reference saw sky: cyan. Unresolved:
/// magenta. No answer (None): mid grey. Other pixels: `background` as dimmed grey (luma / 4),
/// or a flat dark grey when no background is given.
Image hitErrorHeatmap(int width, int height, std::span<const ReflectionRay> rays, std::span<const MethodRayResult> method,
                      std::span<const ReferenceHit> reference, const Image* background = nullptr,
                      const HeatmapOptions& options = {});

}  // namespace cubetrace
