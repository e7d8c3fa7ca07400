// Accuracy of a reflection method against the exact reference on the very same rays: render a
// frame, read its mirror rays back from the G-buffer, trace them with Embree on the CPU, and
// measure hit accuracy, false hits, unresolved share and colour error.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>

#include <cubetrace/renderer.h>
#include <cubetrace/scene.h>

namespace cubetrace {

struct CompareOptions {
    /// Reflections a reference path may have, the G-buffer mirror's included.
    int bounces = 3;
    /// Called with (done, total) rays while the reference traces; may be empty.
    std::function<void(std::size_t, std::size_t)> progress = {};
};

struct CompareResult {
    Image image;      ///< the method's frame
    Image reference;  ///< the same frame with mirror pixels from the reference
    Image error;      ///< per-pixel hit error heatmap (docs/accuracy.md)
    FrameStats stats;
    std::size_t mirrorPixels = 0;
    double hitAccuracy = 0.0, hitAccuracyStrict = 0.0, falseHits = 0.0, unresolved = 0.0;
    double mae = 0.0;
    double psnrDb = 0.0;  ///< +inf for identical mirror pixels
    double ssim = 1.0;
    double referenceMs = 0.0;       ///< wall time of the Embree trace
    double referenceRaysPerSecond = 0.0;
    /// Texture fetches per ray; empty for methods that do not count them.
    std::optional<double> fetchesMean, fetchesMedian, fetchesP99;
};

/// Needs a current OpenGL 4.5 context (HeadlessContext). The scene must be valid.
CompareResult compareWithReference(const Scene& scene, const RenderOptions& options, const CompareOptions& compare = {});

}  // namespace cubetrace
