#include "reference/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <cubetrace/error.h>

namespace cubetrace {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool statusAgrees(const MethodRayResult& m, const ReferenceHit& r) {
    return m.status == r.status && r.status != TraceStatus::None && (m.bounces < 0 || m.bounces == r.bounces);
}

void checkImage(const Image& image, const char* what) {
    CT_CHECK(image.width > 0 && image.height > 0 &&
             image.rgba.size() == std::size_t(image.width) * std::size_t(image.height) * 4)
        << what << " is " << image.width << " x " << image.height << " with " << image.rgba.size() << " bytes";
}

void checkMask(std::span<const std::uint8_t> mask, std::size_t pixels) {
    CT_CHECK(mask.empty() || mask.size() == pixels) << "mask has " << mask.size() << " entries for " << pixels << " pixels";
}

void checkSameSize(const Image& a, const Image& b) {
    checkImage(a, "image a");
    checkImage(b, "image b");
    CT_CHECK_AS(ErrorKind::Input, a.width == b.width && a.height == b.height)
        << "cannot compare a " << a.width << " x " << a.height << " image with a " << b.width << " x " << b.height
        << " one: render both at the same size";
}

double luma(const std::uint8_t* p) { return 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2]; }

}  // namespace

double relativeHitError(const MethodRayResult& method, const ReferenceHit& reference) {
    if (method.status != TraceStatus::Hit || reference.status != TraceStatus::Hit) return kInf;
    const double error = glm::length(glm::dvec3(method.position) - glm::dvec3(reference.position));
    const double length = glm::length(glm::dvec3(reference.position) - glm::dvec3(reference.origin));
    if (length <= 0.0) return error == 0.0 ? 0.0 : kInf;
    return std::isfinite(error) ? error / length : kInf;
}

HitMetrics computeHitMetrics(std::span<const MethodRayResult> method, std::span<const ReferenceHit> reference,
                             const HitMetricsOptions& options) {
    CT_CHECK(method.size() == reference.size()) << method.size() << " method results but " << reference.size()
                                                << " reference hits";
    HitMetrics m;
    m.rays = method.size();
    std::size_t bothHit = 0;
    double errorSum = 0.0;
    for (std::size_t i = 0; i < method.size(); ++i) {
        const MethodRayResult& a = method[i];
        const ReferenceHit& r = reference[i];
        const double error = relativeHitError(a, r);
        if (a.status == TraceStatus::Hit && r.status == TraceStatus::Hit) {
            ++bothHit;
            errorSum += std::isfinite(error) ? error : 0.0;
            m.maxRelativeError = std::max(m.maxRelativeError, error);
        }
        if (statusAgrees(a, r)) {
            const bool sky = r.status == TraceStatus::Sky;
            m.accurate += sky || error <= options.tolerance;
            m.accurateStrict += sky || error <= options.strictTolerance;
        }
        if (a.status == TraceStatus::Hit && !(error <= options.tolerance)) ++m.falseHits;
        if (a.status == TraceStatus::Unresolved) ++m.unresolved;
        if (a.status == TraceStatus::Sky && r.status == TraceStatus::Hit) ++m.missedHits;
    }
    if (m.rays > 0) {
        const double n = double(m.rays);
        m.hitAccuracy = double(m.accurate) / n;
        m.hitAccuracyStrict = double(m.accurateStrict) / n;
        m.falseHitShare = double(m.falseHits) / n;
        m.unresolvedShare = double(m.unresolved) / n;
        m.missedHitShare = double(m.missedHits) / n;
    }
    if (bothHit > 0) m.meanRelativeError = errorSum / double(bothHit);
    return m;
}

double ssim(const Image& a, const Image& b, std::span<const std::uint8_t> mask) {
    checkSameSize(a, b);
    const int w = a.width, h = a.height;
    const std::size_t n = std::size_t(w) * std::size_t(h);
    checkMask(mask, n);

    // The windowed sums S(f) = sum_i g_i f_i of the six fields m, mx, my, mx^2, my^2, mxy (m the
    // 0/1 mask) give every windowed moment restricted to the mask: mu_x = S(mx) / S(m),
    // sigma_x^2 = S(mx^2) / S(m) - mu_x^2, ... The Gaussian is separable, so the sums take
    // 2 x 11 taps per field instead of 121, and pixels beyond the border simply contribute 0.
    constexpr int kRadius = 5;
    constexpr double kSigma = 1.5;
    double g[2 * kRadius + 1];
    for (int k = -kRadius; k <= kRadius; ++k) g[k + kRadius] = std::exp(-double(k * k) / (2.0 * kSigma * kSigma));
    constexpr int kFields = 6;
    constexpr double kL = 255.0, kC1 = (0.01 * kL) * (0.01 * kL), kC2 = (0.03 * kL) * (0.03 * kL);
    std::vector<double> lumaA(n), lumaB(n);
    for (std::size_t i = 0; i < n; ++i) {
        lumaA[i] = luma(&a.rgba[4 * i]);
        lumaB[i] = luma(&b.rgba[4 * i]);
    }
    const auto inMask = [&](std::size_t i) { return mask.empty() || mask[i] != 0; };
    // Horizontal pass into a buffer, vertical pass straight into the score.
    std::vector<std::array<double, kFields>> horizontal(n);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            std::array<double, kFields> s{};
            for (int k = std::max(-kRadius, -x); k <= std::min(kRadius, w - 1 - x); ++k) {
                const std::size_t j = std::size_t(y) * std::size_t(w) + std::size_t(x + k);
                if (!inMask(j)) continue;
                const double gk = g[k + kRadius], xa = lumaA[j], xb = lumaB[j];
                s[0] += gk;
                s[1] += gk * xa;
                s[2] += gk * xb;
                s[3] += gk * xa * xa;
                s[4] += gk * xb * xb;
                s[5] += gk * xa * xb;
            }
            horizontal[std::size_t(y) * std::size_t(w) + std::size_t(x)] = s;
        }
    double total = 0.0;
    std::size_t count = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (!inMask(std::size_t(y) * std::size_t(w) + std::size_t(x))) continue;
            std::array<double, kFields> s{};
            for (int k = std::max(-kRadius, -y); k <= std::min(kRadius, h - 1 - y); ++k) {
                const auto& f = horizontal[std::size_t(y + k) * std::size_t(w) + std::size_t(x)];
                for (std::size_t c = 0; c < kFields; ++c) s[c] += g[k + kRadius] * f[c];
            }
            const double wsum = s[0];  // > 0: the window holds at least the pixel itself
            const double mx = s[1] / wsum, my = s[2] / wsum;
            const double vx = s[3] / wsum - mx * mx, vy = s[4] / wsum - my * my, cxy = s[5] / wsum - mx * my;
            total += ((2.0 * mx * my + kC1) * (2.0 * cxy + kC2)) / ((mx * mx + my * my + kC1) * (vx + vy + kC2));
            ++count;
        }
    return count > 0 ? total / double(count) : 1.0;
}

ImageMetrics compareImages(const Image& a, const Image& b, std::span<const std::uint8_t> mask) {
    checkSameSize(a, b);
    const std::size_t n = std::size_t(a.width) * std::size_t(a.height);
    checkMask(mask, n);
    ImageMetrics m;
    std::array<double, 3> absSum{};
    double squareSum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        if (!(mask.empty() || mask[i])) continue;
        ++m.pixels;
        for (std::size_t c = 0; c < 3; ++c) {
            const double d = double(a.rgba[4 * i + c]) - double(b.rgba[4 * i + c]);
            absSum[c] += std::abs(d);
            squareSum += d * d;
        }
    }
    if (m.pixels > 0) {
        const double p = double(m.pixels);
        for (std::size_t c = 0; c < 3; ++c) m.maeRgb[c] = absSum[c] / p;
        m.mae = (absSum[0] + absSum[1] + absSum[2]) / (3.0 * p);
        m.mse = squareSum / (3.0 * p);
    }
    m.psnr = m.mse > 0.0 ? 10.0 * std::log10(255.0 * 255.0 / m.mse) : kInf;
    m.ssim = ssim(a, b, mask);
    return m;
}

std::vector<std::uint8_t> rayMask(int width, int height, std::span<const ReflectionRay> rays) {
    CT_CHECK(width > 0 && height > 0) << "mask size " << width << " x " << height;
    const std::size_t w = std::size_t(width), h = std::size_t(height);
    std::vector<std::uint8_t> mask(w * h, 0);
    for (const ReflectionRay& ray : rays) {
        CT_CHECK(ray.pixel < w * h) << "ray pixel " << ray.pixel << " outside " << width << " x " << height;
        mask[(h - 1 - ray.pixel / w) * w + ray.pixel % w] = 1;  // GL rows count from the bottom
    }
    return mask;
}

Image hitErrorHeatmap(int width, int height, std::span<const ReflectionRay> rays, std::span<const MethodRayResult> method,
                      std::span<const ReferenceHit> reference, const Image* background, const HeatmapOptions& options) {
    CT_CHECK(width > 0 && height > 0) << "heatmap size " << width << " x " << height;
    CT_CHECK(rays.size() == method.size() && rays.size() == reference.size())
        << rays.size() << " rays, " << method.size() << " method results, " << reference.size() << " reference hits";
    CT_CHECK(options.fullScale > 0.0f && options.decades > 0.0f)
        << "heatmap scale " << options.fullScale << " over " << options.decades << " decades";
    const std::size_t w = std::size_t(width), h = std::size_t(height);
    if (background) {
        checkImage(*background, "heatmap background");
        CT_CHECK(background->width == width && background->height == height)
            << "heatmap background is " << background->width << " x " << background->height << ", heatmap " << width
            << " x " << height;
    }
    Image out{width, height, std::vector<std::uint8_t>(w * h * 4)};
    const auto put = [&](std::size_t i, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
        out.rgba[4 * i + 0] = r;
        out.rgba[4 * i + 1] = g;
        out.rgba[4 * i + 2] = b;
        out.rgba[4 * i + 3] = 255;
    };
    for (std::size_t i = 0; i < w * h; ++i) {
        const auto grey = background ? std::uint8_t(std::lround(luma(&background->rgba[4 * i]) / 4.0)) : std::uint8_t(48);
        put(i, grey, grey, grey);
    }
    const auto byte = [](double v) { return std::uint8_t(std::lround(255.0 * std::clamp(v, 0.0, 1.0))); };
    for (std::size_t k = 0; k < rays.size(); ++k) {
        CT_CHECK(rays[k].pixel < w * h) << "ray pixel " << rays[k].pixel << " outside " << width << " x " << height;
        const std::size_t i = (h - 1 - rays[k].pixel / w) * w + rays[k].pixel % w;
        const MethodRayResult& a = method[k];
        const ReferenceHit& r = reference[k];
        if (a.status == TraceStatus::Unresolved) {
            put(i, 255, 0, 255);
        } else if (a.status == TraceStatus::None) {
            put(i, 128, 128, 128);
        } else if (!statusAgrees(a, r)) {
            put(i, 0, 255, 255);
        } else if (r.status == TraceStatus::Sky) {
            put(i, 20, 30, 90);
        } else {
            // Logarithmic ramp: t = 1 at fullScale, 0 at fullScale / 10^decades and below.
            const double e = relativeHitError(a, r);
            const double t = e <= 0.0 ? 0.0 : std::clamp(1.0 + std::log10(e / options.fullScale) / options.decades, 0.0, 1.0);
            put(i, byte(3.0 * t), byte(3.0 * t - 1.0), byte(3.0 * t - 2.0));
        }
    }
    return out;
}

}  // namespace cubetrace
