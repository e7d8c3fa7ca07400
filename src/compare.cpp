// compareWithReference: one frame of a method, and the exact answer for its rays.
#include <cubetrace/compare.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <type_traits>

#include <cubetrace/error.h>

#include "passes/gbuffer.h"
#include "passes/reflection_target.h"
#include "reference/embree_tracer.h"
#include "reference/metrics.h"
#include "reference/rays.h"

namespace cubetrace {

struct ReferenceFrame::Data {
    int width = 0, height = 0, bounces = 0;
    double traceMs = 0.0;
    std::vector<ReflectionRay> rays;
    std::vector<ReferenceHit> hits;  ///< hits[i] belongs to rays[i]
};

int ReferenceFrame::width() const { return data_ ? data_->width : 0; }
int ReferenceFrame::height() const { return data_ ? data_->height : 0; }
int ReferenceFrame::bounces() const { return data_ ? data_->bounces : 0; }
std::size_t ReferenceFrame::rays() const { return data_ ? data_->rays.size() : 0; }
double ReferenceFrame::traceMs() const { return data_ ? data_->traceMs : 0.0; }

namespace {

// Cache format: this header, then the rays and the hits as stored in memory. The element sizes
// in the header reject a file written by a build whose structs differ; the magic's digits are
// bumped whenever the meaning of a field changes.
constexpr char kMagic[8] = {'C', 'T', 'R', 'E', 'F', '0', '0', '1'};
struct Header {
    char magic[8];
    std::uint32_t raySize, hitSize;
    std::int32_t width, height, bounces, pad;
    std::uint64_t count;
    double traceMs;
};
static_assert(std::is_trivially_copyable_v<ReflectionRay> && std::is_trivially_copyable_v<ReferenceHit>);
static_assert(std::is_trivially_copyable_v<Header>);

bool sameRays(const std::vector<ReflectionRay>& a, const std::vector<ReflectionRay>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (a[i].pixel != b[i].pixel || a[i].mesh != b[i].mesh || a[i].origin != b[i].origin ||
            a[i].direction != b[i].direction)
            return false;
    return true;
}

}  // namespace

std::string ReferenceFrame::serialize() const {
    CT_CHECK(data_) << "serialize: empty reference";
    Header h{};
    std::memcpy(h.magic, kMagic, sizeof kMagic);
    h.raySize = sizeof(ReflectionRay);
    h.hitSize = sizeof(ReferenceHit);
    h.width = data_->width;
    h.height = data_->height;
    h.bounces = data_->bounces;
    h.count = data_->rays.size();
    h.traceMs = data_->traceMs;
    std::string out(sizeof h + h.count * (h.raySize + h.hitSize), '\0');
    std::memcpy(out.data(), &h, sizeof h);
    if (h.count > 0) {
        std::memcpy(out.data() + sizeof h, data_->rays.data(), h.count * h.raySize);
        std::memcpy(out.data() + sizeof h + h.count * h.raySize, data_->hits.data(), h.count * h.hitSize);
    }
    return out;
}

std::optional<ReferenceFrame> ReferenceFrame::deserialize(std::string_view bytes) {
    Header h{};
    if (bytes.size() < sizeof h) return std::nullopt;
    std::memcpy(&h, bytes.data(), sizeof h);
    if (std::memcmp(h.magic, kMagic, sizeof kMagic) != 0 || h.raySize != sizeof(ReflectionRay) ||
        h.hitSize != sizeof(ReferenceHit) || h.width <= 0 || h.height <= 0 || h.bounces < 1 ||
        h.bounces > kMaxReferenceBounces)
        return std::nullopt;
    const std::uint64_t pixels = std::uint64_t(h.width) * std::uint64_t(h.height);
    if (h.count > pixels || bytes.size() != sizeof h + h.count * (std::uint64_t(h.raySize) + h.hitSize)) return std::nullopt;
    auto d = std::make_shared<Data>();
    d->width = h.width;
    d->height = h.height;
    d->bounces = h.bounces;
    d->traceMs = h.traceMs;
    d->rays.resize(h.count);
    d->hits.resize(h.count);
    if (h.count > 0) {
        std::memcpy(d->rays.data(), bytes.data() + sizeof h, h.count * h.raySize);
        std::memcpy(d->hits.data(), bytes.data() + sizeof h + h.count * h.raySize, h.count * h.hitSize);
    }
    for (std::size_t i = 0; i < d->rays.size(); ++i)
        if (d->rays[i].pixel >= pixels || (d->hits[i].status != TraceStatus::Hit && d->hits[i].status != TraceStatus::Sky))
            return std::nullopt;
    return ReferenceFrame(std::move(d));
}

CompareResult compareWithReference(const Scene& scene, const RenderOptions& options, const CompareOptions& compare) {
    FrameStats stats;
    FrameCapture capture;
    Image image;
    {
        Renderer renderer(scene, options);
        image = renderer.render(&stats, &capture);
    }
    return compareFrame(scene, std::move(image), stats, capture, compare);
}

CompareResult compareFrame(const Scene& scene, Image image, const FrameStats& stats, const FrameCapture& capture,
                           const CompareOptions& compare) {
    CT_CHECK_AS(ErrorKind::Usage, compare.bounces >= 1 && compare.bounces <= kMaxReferenceBounces)
        << "--bounces " << compare.bounces << ": must be 1.." << kMaxReferenceBounces;
    const std::size_t pixels = std::size_t(capture.width) * std::size_t(capture.height);
    CT_CHECK(capture.width > 0 && capture.height > 0 && capture.position.size() == pixels &&
             capture.normal.size() == pixels && capture.ids.size() == pixels && capture.hit.size() == pixels &&
             capture.info.size() == pixels)
        << "compareFrame: incomplete capture of a " << capture.width << "x" << capture.height << " frame";
    CT_CHECK(image.width == capture.width && image.height == capture.height)
        << "compareFrame: image " << image.width << "x" << image.height << ", capture " << capture.width << "x"
        << capture.height;
    CompareResult out;
    out.image = std::move(image);
    out.stats = stats;
    std::vector<ReflectionRay> rays = reflectionRays(capture);
    out.mirrorPixels = rays.size();

    // Reuse only what provably belongs to these rays: same budget, bit-identical rays.
    const ReferenceFrame* given = compare.reference;
    if (given && !given->empty() && given->bounces() == compare.bounces && given->width() == capture.width &&
        given->height() == capture.height && sameRays(given->data()->rays, rays)) {
        out.referenceFrame = *given;
        out.referenceReused = true;
    } else {
        const ReferenceTracer tracer(scene);
        auto d = std::make_shared<ReferenceFrame::Data>();
        const auto start = std::chrono::steady_clock::now();
        d->hits = tracer.trace(rays, {.maxBounces = compare.bounces, .progress = compare.progress});
        d->traceMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
        d->width = capture.width;
        d->height = capture.height;
        d->bounces = compare.bounces;
        d->rays = std::move(rays);
        out.referenceFrame = ReferenceFrame(std::move(d));
    }
    const std::vector<ReflectionRay>& frameRays = out.referenceFrame.data()->rays;
    const std::vector<ReferenceHit>& reference = out.referenceFrame.data()->hits;
    out.referenceMs = out.referenceFrame.traceMs();
    out.referenceRaysPerSecond = out.referenceMs > 0.0 ? double(frameRays.size()) / (out.referenceMs * 1e-3) : 0.0;

    std::vector<MethodRayResult> method(frameRays.size());
    for (std::size_t i = 0; i < frameRays.size(); ++i) {
        const glm::vec4 h = capture.hit[frameRays[i].pixel];
        method[i].status = TraceStatus(int(h.w + 0.5f));
        method[i].position = glm::vec3(h);
        // Every method writes its path's extra mirror bounces (0 for one that follows none, as
        // envmap): a sky or hit reached through another number of mirrors is not the reference's.
        method[i].bounces = unpackRayInfo(capture.info[frameRays[i].pixel].y).bounces;
    }
    if (capture.countsFetches && !frameRays.empty()) {
        std::vector<double> fetches;
        fetches.reserve(frameRays.size());
        for (const ReflectionRay& ray : frameRays) fetches.push_back(double(capture.info[ray.pixel].x));
        std::sort(fetches.begin(), fetches.end());
        double sum = 0.0;
        for (double f : fetches) sum += f;
        out.fetchesMean = sum / double(fetches.size());
        const std::size_t n = fetches.size();
        out.fetchesMedian = n % 2 == 1 ? fetches[n / 2] : 0.5 * (fetches[n / 2 - 1] + fetches[n / 2]);
        // Nearest-rank percentile: the smallest count that 99 % of the rays stay at or below.
        out.fetchesP99 = fetches[std::min(fetches.size() - 1, std::size_t(std::ceil(0.99 * double(fetches.size()))) - 1)];
    }
    if (capture.countsBytes && !frameRays.empty()) {
        double sum = 0.0;  // exact: a frame's bytes stay far below 2^53
        for (const ReflectionRay& ray : frameRays) sum += double(capture.info[ray.pixel].z);
        out.bytesPerRay = sum / double(frameRays.size());
    }
    const HitMetrics hits = computeHitMetrics(method, reference);
    out.hitAccuracy = hits.hitAccuracy;
    out.hitAccuracyStrict = hits.hitAccuracyStrict;
    out.falseHits = hits.falseHitShare;
    out.unresolved = hits.unresolvedShare;
    out.missedHits = hits.missedHitShare;

    out.reference = referenceImage(scene, out.image, frameRays, reference);
    const std::vector<std::uint8_t> mask = rayMask(capture.width, capture.height, frameRays);
    if (!frameRays.empty()) {
        const ImageMetrics colour = compareImages(out.image, out.reference, mask);
        out.mae = colour.mae;
        out.psnrDb = colour.psnr;
        out.ssim = colour.ssim;
    }
    out.error = hitErrorHeatmap(capture.width, capture.height, frameRays, method, reference, &out.image);
    return out;
}

}  // namespace cubetrace
