// compareWithReference: one frame of a method, and the exact answer for its rays.
#include <cubetrace/compare.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include <cubetrace/error.h>

#include "passes/gbuffer.h"
#include "reference/embree_tracer.h"
#include "reference/metrics.h"
#include "reference/rays.h"

namespace cubetrace {

CompareResult compareWithReference(const Scene& scene, const RenderOptions& options, const CompareOptions& compare) {
    CT_CHECK_AS(ErrorKind::Usage, compare.bounces >= 1 && compare.bounces <= kMaxReferenceBounces)
        << "--bounces " << compare.bounces << ": must be 1.." << kMaxReferenceBounces;
    CompareResult out;
    FrameCapture capture;
    {
        Renderer renderer(scene, options);
        out.image = renderer.render(&out.stats, &capture);
    }
    GBufferData g;
    g.width = capture.width;
    g.height = capture.height;
    g.position = std::move(capture.position);
    g.normal = std::move(capture.normal);
    g.ids = std::move(capture.ids);
    const std::vector<ReflectionRay> rays = reflectionRays(g, capture.eye);
    out.mirrorPixels = rays.size();

    const ReferenceTracer tracer(scene);
    const auto start = std::chrono::steady_clock::now();
    const std::vector<ReferenceHit> reference =
        tracer.trace(rays, {.maxBounces = compare.bounces, .progress = compare.progress});
    out.referenceMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    out.referenceRaysPerSecond = out.referenceMs > 0.0 ? double(rays.size()) / (out.referenceMs * 1e-3) : 0.0;

    std::vector<MethodRayResult> method(rays.size());
    for (std::size_t i = 0; i < rays.size(); ++i) {
        const glm::vec4 h = capture.hit[rays[i].pixel];
        method[i].status = TraceStatus(int(h.w + 0.5f));
        method[i].position = glm::vec3(h);
    }
    if (capture.countsFetches && !rays.empty()) {
        std::vector<double> fetches;
        fetches.reserve(rays.size());
        for (const ReflectionRay& ray : rays) fetches.push_back(double(capture.info[ray.pixel].x));
        std::sort(fetches.begin(), fetches.end());
        double sum = 0.0;
        for (double f : fetches) sum += f;
        out.fetchesMean = sum / double(fetches.size());
        out.fetchesMedian = fetches[fetches.size() / 2];
        // Nearest-rank percentile: the smallest count that 99 % of the rays stay at or below.
        out.fetchesP99 = fetches[std::min(fetches.size() - 1, std::size_t(std::ceil(0.99 * double(fetches.size()))) - 1)];
    }
    const HitMetrics hits = computeHitMetrics(method, reference);
    out.hitAccuracy = hits.hitAccuracy;
    out.hitAccuracyStrict = hits.hitAccuracyStrict;
    out.falseHits = hits.falseHitShare;
    out.unresolved = hits.unresolvedShare;

    out.reference = referenceImage(scene, out.image, rays, reference);
    const std::vector<std::uint8_t> mask = rayMask(g.width, g.height, rays);
    if (!rays.empty()) {
        const ImageMetrics colour = compareImages(out.image, out.reference, mask);
        out.mae = colour.mae;
        out.psnrDb = colour.psnr;
        out.ssim = colour.ssim;
    }
    out.error = hitErrorHeatmap(g.width, g.height, rays, method, reference, &out.image);
    return out;
}

}  // namespace cubetrace
