// Accuracy of a reflection method against the exact reference on the very same rays: render a
// frame, read its mirror rays back from the G-buffer, trace them with Embree on the CPU, and
// measure hit accuracy, false hits, unresolved share and colour error.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include <cubetrace/renderer.h>
#include <cubetrace/scene.h>

namespace cubetrace {

/// The exact answer for one frame's mirror rays: the rays as read from the G-buffer and the
/// Embree hit of each. Every method renders the same G-buffer for a scene, camera and size, so
/// one reference serves all methods and probe sizes of that frame (the benchmark traces it once
/// and caches it on disk). Copies share the data.
class ReferenceFrame {
public:
    struct Data;  ///< defined in src/compare.cpp
    ReferenceFrame() = default;
    explicit ReferenceFrame(std::shared_ptr<const Data> data) : data_(std::move(data)) {}

    bool empty() const { return !data_; }
    int width() const;
    int height() const;
    int bounces() const;    ///< the reference's ReferenceTraceOptions::maxBounces
    std::size_t rays() const;
    double traceMs() const;  ///< wall time of the Embree trace that produced it
    const Data* data() const { return data_.get(); }

    /// A versioned binary form, for a cache file (same machine architecture).
    std::string serialize() const;
    /// std::nullopt when the bytes are not a reference in this build's format (truncated,
    /// another version, inconsistent sizes): the caller traces it anew.
    static std::optional<ReferenceFrame> deserialize(std::string_view bytes);

private:
    std::shared_ptr<const Data> data_;
};

struct CompareOptions {
    /// Reflections a reference path may have, the G-buffer mirror's included.
    int bounces = 3;
    /// Called with (done, total) rays while the reference traces; may be empty.
    std::function<void(std::size_t, std::size_t)> progress = {};
    /// A reference traced before for the same frame (scene, camera, size). It is used when its
    /// bounces agree and its rays are bit-identical to this frame's; otherwise the reference
    /// is traced anew (so a stale cache can cost time, never correctness).
    const ReferenceFrame* reference = nullptr;
};

struct CompareResult {
    Image image;      ///< the method's frame
    Image reference;  ///< the same frame with mirror pixels from the reference
    Image error;      ///< per-pixel hit error heatmap (docs/accuracy.md)
    FrameStats stats;
    std::size_t mirrorPixels = 0;
    double hitAccuracy = 0.0, hitAccuracyStrict = 0.0, falseHits = 0.0, unresolved = 0.0;
    double missedHits = 0.0;  ///< share of rays the method calls sky where the reference hits a surface
    double mae = 0.0;
    double psnrDb = 0.0;  ///< +inf for identical mirror pixels
    double ssim = 1.0;
    double referenceMs = 0.0;       ///< wall time of the Embree trace (the original one when reused)
    double referenceRaysPerSecond = 0.0;
    /// Texture fetches per ray; empty for methods that do not count them.
    std::optional<double> fetchesMean, fetchesMedian, fetchesP99;
    /// Mean bytes read per ray (probe texels and BVH records, docs/accuracy.md); empty for
    /// methods that do not count them.
    std::optional<double> bytesPerRay;
    ReferenceFrame referenceFrame;  ///< the reference used: pass it on to compare more methods
    bool referenceReused = false;   ///< CompareOptions::reference matched and was used
};

/// Needs a current OpenGL 4.5 context (HeadlessContext). The scene must be valid.
CompareResult compareWithReference(const Scene& scene, const RenderOptions& options, const CompareOptions& compare = {});

/// The same for a frame the caller rendered: `image`, `stats` and `capture` come from one
/// Renderer::render(&stats, &capture) of `scene` (the benchmark keeps its renderer to time
/// repeated frames). Needs no GL context.
CompareResult compareFrame(const Scene& scene, Image image, const FrameStats& stats, const FrameCapture& capture,
                           const CompareOptions& compare = {});

}  // namespace cubetrace
