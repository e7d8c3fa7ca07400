// Accuracy metrics: image comparison (MAE, PSNR, SSIM) on crafted images, SSIM against a
// direct evaluation of its definition, hit metrics on result sets with known answers, and the
// heatmap's colours.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <cubetrace/error.h>

#include "reference/metrics.h"

namespace cubetrace {
namespace {

Image randomImage(int w, int h, int lo, int hi, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> value(lo, hi);
    Image image{w, h, std::vector<std::uint8_t>(std::size_t(w) * std::size_t(h) * 4)};
    for (std::size_t i = 0; i < image.rgba.size(); ++i) image.rgba[i] = (i % 4 == 3) ? 255 : std::uint8_t(value(rng));
    return image;
}

// A smooth image (gradients and a disc), so SSIM's structure term has structure to compare.
Image smoothImage(int w, int h) {
    Image image{w, h, std::vector<std::uint8_t>(std::size_t(w) * std::size_t(h) * 4, 255)};
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            std::uint8_t* p = &image.rgba[4 * (std::size_t(y) * std::size_t(w) + std::size_t(x))];
            const bool disc = (x - w / 2) * (x - w / 2) + (y - h / 2) * (y - h / 2) < (w / 4) * (w / 4);
            p[0] = std::uint8_t(40 + 150 * x / w);
            p[1] = std::uint8_t(disc ? 200 : 60 + 100 * y / h);
            p[2] = std::uint8_t(disc ? 30 : 120);
        }
    return image;
}

Image addNoise(const Image& in, int amplitude, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> noise(-amplitude, amplitude);
    Image out = in;
    for (std::size_t i = 0; i < out.rgba.size(); ++i)
        if (i % 4 != 3) out.rgba[i] = std::uint8_t(std::clamp(int(out.rgba[i]) + noise(rng), 0, 255));
    return out;
}

// ---- image metrics ---------------------------------------------------------------------------

TEST(ImageMetrics, IdenticalImagesAreExact) {
    const Image a = randomImage(40, 30, 0, 255, 1);
    const ImageMetrics m = compareImages(a, a);
    EXPECT_EQ(m.pixels, 40u * 30u);
    EXPECT_EQ(m.mae, 0.0);
    EXPECT_EQ(m.mse, 0.0);
    EXPECT_TRUE(std::isinf(m.psnr) && m.psnr > 0.0);
    EXPECT_EQ(m.ssim, 1.0);  // numerator and denominator are the same products, exactly
}

TEST(ImageMetrics, ConstantOffsetGivesExactMaeAndPsnr) {
    const Image a = randomImage(33, 21, 20, 200, 2);
    Image b = a;
    for (std::size_t i = 0; i < b.rgba.size(); ++i)
        if (i % 4 != 3) b.rgba[i] = std::uint8_t(b.rgba[i] + 10);
    const ImageMetrics m = compareImages(a, b);
    EXPECT_DOUBLE_EQ(m.mae, 10.0);
    for (double c : m.maeRgb) EXPECT_DOUBLE_EQ(c, 10.0);
    EXPECT_DOUBLE_EQ(m.mse, 100.0);
    EXPECT_NEAR(m.psnr, 28.130803608679106, 1e-9);  // 10 log10(255^2 / 100)
    EXPECT_LT(m.ssim, 1.0);  // the luminance term sees the offset

    // An offset in red only: MAE and MSE average over the three channels.
    Image c = a;
    for (std::size_t i = 0; i < c.rgba.size(); i += 4) c.rgba[i] = std::uint8_t(c.rgba[i] + 12);
    const ImageMetrics red = compareImages(a, c);
    EXPECT_DOUBLE_EQ(red.mae, 4.0);
    EXPECT_DOUBLE_EQ(red.maeRgb[0], 12.0);
    EXPECT_DOUBLE_EQ(red.maeRgb[1], 0.0);
    EXPECT_DOUBLE_EQ(red.mse, 48.0);
    // Alpha is not colour: a different alpha changes nothing.
    Image d = a;
    for (std::size_t i = 3; i < d.rgba.size(); i += 4) d.rgba[i] = 0;
    EXPECT_EQ(compareImages(a, d).mae, 0.0);
}

TEST(ImageMetrics, MaskLimitsEveryMetricToItsPixels) {
    const Image a = smoothImage(32, 24);
    Image b = a;
    std::vector<std::uint8_t> mask(32 * 24, 0);
    for (int y = 4; y < 12; ++y)
        for (int x = 8; x < 20; ++x) mask[std::size_t(y) * 32 + std::size_t(x)] = 1;
    // Wreck every pixel outside the mask.
    for (std::size_t i = 0; i < mask.size(); ++i)
        if (!mask[i]) b.rgba[4 * i] = b.rgba[4 * i + 1] = b.rgba[4 * i + 2] = 0;
    const ImageMetrics m = compareImages(a, b, mask);
    EXPECT_EQ(m.pixels, 8u * 12u);
    EXPECT_EQ(m.mae, 0.0);
    EXPECT_TRUE(std::isinf(m.psnr));
    EXPECT_EQ(m.ssim, 1.0);  // windows never reach outside the mask
    EXPECT_GT(compareImages(a, b).mae, 0.0);
    EXPECT_LT(ssim(a, b), 0.9);
    const std::vector<std::uint8_t> wrongSize(10, 1);
    EXPECT_THROW(compareImages(a, b, wrongSize), Error);
}

TEST(ImageMetrics, SsimOfConstantImagesIsTheLuminanceTerm) {
    // No variance, so SSIM = (2 mu_a mu_b + C1) / (mu_a^2 + mu_b^2 + C1), C1 = (0.01 * 255)^2.
    Image a{16, 16, std::vector<std::uint8_t>(16 * 16 * 4, 100)}, b{16, 16, std::vector<std::uint8_t>(16 * 16 * 4, 110)};
    const double c1 = 6.5025;
    EXPECT_NEAR(ssim(a, b), (2.0 * 100 * 110 + c1) / (100.0 * 100 + 110.0 * 110 + c1), 1e-12);
}

TEST(ImageMetrics, SsimOfANoisyCopyIsBelowOneAndSymmetric) {
    const Image a = smoothImage(64, 48);
    const Image light = addNoise(a, 8, 3), heavy = addNoise(a, 40, 4);
    const double sLight = ssim(a, light), sHeavy = ssim(a, heavy);
    EXPECT_LT(sLight, 1.0);
    EXPECT_GT(sLight, 0.0);
    EXPECT_LT(sHeavy, sLight);  // more noise, less similar
    EXPECT_NEAR(ssim(light, a), sLight, 1e-12);
    EXPECT_NEAR(ssim(heavy, a), sHeavy, 1e-12);
    EXPECT_NEAR(compareImages(heavy, a).ssim, sHeavy, 1e-12);
}

// SSIM straight from its definition: at every mask pixel, the Gaussian-weighted moments over
// the 11 x 11 window cut to the image and the mask, weights renormalised.
double bruteForceSsim(const Image& a, const Image& b, const std::vector<std::uint8_t>& mask) {
    const auto luma = [](const Image& im, int x, int y) {
        const std::uint8_t* p = &im.rgba[4 * (std::size_t(y) * std::size_t(im.width) + std::size_t(x))];
        return 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2];
    };
    double total = 0.0;
    int count = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            if (!mask[std::size_t(y) * std::size_t(a.width) + std::size_t(x)]) continue;
            double wsum = 0.0, ma = 0.0, mb = 0.0;
            for (int pass = 0; pass < 2; ++pass) {
                double va = 0.0, vb = 0.0, cab = 0.0;
                for (int dy = -5; dy <= 5; ++dy)
                    for (int dx = -5; dx <= 5; ++dx) {
                        const int u = x + dx, v = y + dy;
                        if (u < 0 || v < 0 || u >= a.width || v >= a.height) continue;
                        if (!mask[std::size_t(v) * std::size_t(a.width) + std::size_t(u)]) continue;
                        const double g = std::exp(-(dx * dx + dy * dy) / (2.0 * 1.5 * 1.5));
                        const double la = luma(a, u, v), lb = luma(b, u, v);
                        if (pass == 0) {
                            wsum += g;
                            ma += g * la;
                            mb += g * lb;
                        } else {
                            va += g * (la - ma) * (la - ma);
                            vb += g * (lb - mb) * (lb - mb);
                            cab += g * (la - ma) * (lb - mb);
                        }
                    }
                if (pass == 0) {
                    ma /= wsum;
                    mb /= wsum;
                } else {
                    va /= wsum;
                    vb /= wsum;
                    cab /= wsum;
                    const double c1 = std::pow(0.01 * 255, 2), c2 = std::pow(0.03 * 255, 2);
                    total += ((2 * ma * mb + c1) * (2 * cab + c2)) / ((ma * ma + mb * mb + c1) * (va + vb + c2));
                    ++count;
                }
            }
        }
    return total / count;
}

TEST(ImageMetrics, SsimMatchesItsDefinition) {
    const Image a = smoothImage(23, 19), b = addNoise(a, 25, 5);
    std::vector<std::uint8_t> all(23 * 19, 1), some(23 * 19, 0);
    std::mt19937 rng(6);
    for (auto& m : some) m = std::uint8_t(rng() % 3 != 0);
    // The separable evaluation reorders the sums: agreement to rounding.
    EXPECT_NEAR(ssim(a, b), bruteForceSsim(a, b, all), 1e-10);
    EXPECT_NEAR(ssim(a, b, some), bruteForceSsim(a, b, some), 1e-10);
}

TEST(ImageMetrics, ImagesOfDifferentSizeAreAnInputError) {
    const Image a = randomImage(8, 8, 0, 255, 7), b = randomImage(8, 9, 0, 255, 8);
    try {
        compareImages(a, b);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Input);
        EXPECT_NE(std::string(e.what()).find("8 x 9"), std::string::npos) << e.what();
    }
}

// ---- hit metrics -----------------------------------------------------------------------------

ReferenceHit refHit(glm::vec3 origin, glm::vec3 position, int bounces = 0) {
    ReferenceHit r;
    r.status = TraceStatus::Hit;
    r.origin = origin;
    r.position = position;
    r.bounces = bounces;
    return r;
}

ReferenceHit refSky() {
    ReferenceHit r;
    r.status = TraceStatus::Sky;
    return r;
}

MethodRayResult hitAt(glm::vec3 p, int bounces = -1) { return {TraceStatus::Hit, p, bounces}; }

TEST(HitMetrics, CraftedResultsGiveKnownCounts) {
    const glm::vec3 o(0.0f), p(10.0f, 0.0f, 0.0f);  // reference rays 10 long
    // A two-segment reference path: the final segment starts at (10, 5, 0), 5 long.
    const ReferenceHit twoSegments = refHit({10, 5, 0}, p, 1);
    const std::vector<std::pair<MethodRayResult, ReferenceHit>> cases = {
        {hitAt(p, 0), refHit(o, p)},                          // a: exact: accurate, strict
        {hitAt({10, 0.05f, 0}), refHit(o, p)},                // b: 0.5 %: accurate only
        {hitAt({10, 0.005f, 0}), refHit(o, p)},               // c: 0.05 %: accurate, strict
        {hitAt({10, 0.2f, 0}), refHit(o, p)},                 // d: 2 %: false hit
        {{TraceStatus::Sky, {}, -1}, refHit(o, p)},           // e: missed hit
        {hitAt(p), refSky()},                                 // f: hit where there is sky: false hit
        {{TraceStatus::Sky, {}, 0}, refSky()},                // g: both sky: accurate, strict
        {{TraceStatus::Unresolved, {}, -1}, refHit(o, p)},    // h: unresolved
        {hitAt(p, 0), twoSegments},                           // i: right point, bounce missed
        {hitAt({10, 0.07f, 0}), twoSegments},                 // j: 1.4 % of the final segment: false hit
        {hitAt({10, 0.04f, 0}, 1), twoSegments},              // k: 0.8 % of the final segment: accurate
        {{TraceStatus::None, {}, -1}, refHit(o, p)},          // l: no answer at all
    };
    std::vector<MethodRayResult> method;
    std::vector<ReferenceHit> reference;
    for (const auto& [m, r] : cases) {
        method.push_back(m);
        reference.push_back(r);
    }
    const HitMetrics m = computeHitMetrics(method, reference);
    EXPECT_EQ(m.rays, 12u);
    EXPECT_EQ(m.accurate, 5u);        // a b c g k
    EXPECT_EQ(m.accurateStrict, 3u);  // a c g
    EXPECT_EQ(m.falseHits, 3u);       // d f j
    EXPECT_EQ(m.unresolved, 1u);      // h
    EXPECT_EQ(m.missedHits, 1u);      // e
    EXPECT_DOUBLE_EQ(m.hitAccuracy, 5.0 / 12.0);
    EXPECT_DOUBLE_EQ(m.hitAccuracyStrict, 3.0 / 12.0);
    EXPECT_DOUBLE_EQ(m.falseHitShare, 3.0 / 12.0);
    EXPECT_DOUBLE_EQ(m.unresolvedShare, 1.0 / 12.0);
    // Both hit in a b c d i j k: errors 0, 0.005, 0.0005, 0.02, 0, 0.014, 0.008.
    EXPECT_NEAR(m.meanRelativeError, 0.0475 / 7.0, 1e-7);
    EXPECT_NEAR(m.maxRelativeError, 0.02, 1e-7);

    // 5 % tolerance: d and j become accurate (j reports no bounce count, so only its final hit
    // is judged; i's count is wrong, so it stays inaccurate), and f is the only false hit left.
    const HitMetrics loose = computeHitMetrics(method, reference, {.tolerance = 0.05f, .strictTolerance = 0.001f});
    EXPECT_EQ(loose.accurate, 7u);  // a b c d g j k
    EXPECT_EQ(loose.accurateStrict, 3u);
    EXPECT_EQ(loose.falseHits, 1u);
}

TEST(HitMetrics, EdgeCases) {
    EXPECT_EQ(computeHitMetrics({}, {}).hitAccuracy, 0.0);
    EXPECT_TRUE(std::isinf(relativeHitError(hitAt({1, 0, 0}), refSky())));
    EXPECT_TRUE(std::isinf(relativeHitError({TraceStatus::Sky, {}, -1}, refHit({0, 0, 0}, {1, 0, 0}))));
    EXPECT_NEAR(relativeHitError(hitAt({2, 0.1f, 0}), refHit({0, 0, 0}, {2, 0, 0})), 0.05, 1e-7);
    const std::vector<MethodRayResult> one = {hitAt({0, 0, 0})};
    EXPECT_THROW(computeHitMetrics(one, {}), Error);
}

// ---- masks and heatmap -----------------------------------------------------------------------

TEST(HitMetrics, RayMaskFlipsGlRowsToImageRows) {
    const std::vector<ReflectionRay> rays = {{{}, {}, 0, 0}, {{}, {}, 5, 0}};
    const std::vector<std::uint8_t> mask = rayMask(3, 2, rays);
    // GL pixel 0 = (0, bottom row) = image index 3; GL pixel 5 = (2, top row) = image index 2.
    EXPECT_EQ(mask, (std::vector<std::uint8_t>{0, 0, 1, 1, 0, 0}));
}

TEST(HitMetrics, HeatmapColoursEachCase) {
    const int w = 4, h = 2;
    const glm::vec3 o(0.0f), p(10.0f, 0.0f, 0.0f);
    std::vector<ReflectionRay> rays;
    std::vector<MethodRayResult> method;
    std::vector<ReferenceHit> reference;
    const auto add = [&](std::uint32_t pixel, MethodRayResult m, ReferenceHit r) {
        rays.push_back({{}, {}, pixel, 0});
        method.push_back(m);
        reference.push_back(r);
    };
    add(0, hitAt(p), refHit(o, p));                              // exact
    add(1, {TraceStatus::Unresolved, {}, -1}, refHit(o, p));     // unresolved
    add(2, hitAt({10, 0.1f, 0}), refHit(o, p));                  // 1 % = full scale
    add(3, hitAt({10, 0.01f, 0}), refHit(o, p));                 // 0.1 %: two thirds up the ramp
    add(4, {TraceStatus::Sky, {}, -1}, refHit(o, p));            // status disagrees
    add(5, {TraceStatus::Sky, {}, -1}, refSky());                // both sky
    add(6, {TraceStatus::None, {}, -1}, refHit(o, p));           // no answer
    // GL pixel 7 is no mirror pixel.
    const Image background{w, h, std::vector<std::uint8_t>(w * h * 4, 200)};
    const Image heat = hitErrorHeatmap(w, h, rays, method, reference, &background);
    const auto at = [&](std::uint32_t glPixel) {
        const std::size_t x = glPixel % w, row = std::size_t(h - 1) - glPixel / w;
        const std::uint8_t* q = &heat.rgba[4 * (row * w + x)];
        return std::vector<int>{q[0], q[1], q[2], q[3]};
    };
    EXPECT_EQ(at(0), (std::vector<int>{0, 0, 0, 255}));
    EXPECT_EQ(at(1), (std::vector<int>{255, 0, 255, 255}));
    EXPECT_EQ(at(2), (std::vector<int>{255, 255, 255, 255}));
    EXPECT_EQ(at(3), (std::vector<int>{255, 255, 0, 255}));
    EXPECT_EQ(at(4), (std::vector<int>{0, 255, 255, 255}));
    EXPECT_EQ(at(5), (std::vector<int>{20, 30, 90, 255}));
    EXPECT_EQ(at(6), (std::vector<int>{128, 128, 128, 255}));
    EXPECT_EQ(at(7), (std::vector<int>{50, 50, 50, 255}));  // background luma 200, dimmed to a quarter
    // Without a background, non-mirror pixels are flat dark grey.
    const Image plain = hitErrorHeatmap(w, h, rays, method, reference);
    EXPECT_EQ(plain.rgba[4 * 3], 48);
}

}  // namespace
}  // namespace cubetrace
