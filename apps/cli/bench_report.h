// The bench's results and what is written from them: the rows the runner measured, the
// summary, results.json / .csv / .md, summary.txt and report.html (its SVG plots are in
// bench_plots.h). No GL here: the runner (bench.cpp) hands over finished rows and images.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include <cubetrace/renderer.h>

#include "bench.h"

namespace cubetrace::cli::bench {

// ---- formatting, shared by the runner's progress lines and the writers -----------------------

double median(std::vector<double> v);
std::string fixed(double v, int digits);                ///< "–" for NaN, "∞" for infinity
std::string ms(double v);                               ///< milliseconds, three significant digits
std::string percent(double v, int digits = 1);          ///< 0.123 -> "12.3 %"; 1e-6 -> "< 0.1 %", 0.99999 -> "> 99.9 %"
std::string clockTime(double seconds);                  ///< "m:ss" or "h:mm:ss"
std::string probeLabel(int size);                       ///< "512²"; "–" for 0 (no probes)
std::string budgetLabel(const std::optional<int>& b);   ///< "4"; "–" where the placement used none
std::string layersLabel(int n);                         ///< "1 layer", "4 layers"
std::string htmlEscape(std::string_view s);
std::string pngDataUrl(const Image& image);

// ---- what the runner measured ------------------------------------------------------------------

struct PassTime {
    std::string name;
    double median = 0.0, min = 0.0, max = 0.0;
    std::vector<double> samples;
};

struct Row {
    std::string scene, method;
    int probeSize = 0;  ///< 0: the method uses no probes
    /// Depth layers the probes had (FrameStats::layers): 0 without probes, 1 for methods that
    /// read layer 0 only whatever --layers says.
    int layers = 0;
    /// Whether the method traces the probes' layers, so that each --layers value is its own row.
    bool tracesLayers = false;
    /// The automatic placement's budget; unset where it placed nothing (--probes, the scene's
    /// own probes, or a method without probes).
    std::optional<int> probeBudget;
    /// Where the probes came from: "probes" (--probes), "scene", "auto", "view"; empty without.
    std::string probeSource;
    int width = 0, height = 0, bounces = 0;
    std::vector<glm::vec3> probes;
    std::size_t mirrorPixels = 0, triangles = 0;
    nlohmann::json metrics;  ///< the compared frame's metrics.json, as `compare` writes it (metricsJson)
    std::string timing, glRenderer;
    double hitAccuracy = 0, hitAccuracyStrict = 0, falseHits = 0, missedHits = 0, unresolved = 0, mae = 0, psnr = 0, ssim = 0;
    double referenceMs = 0;
    bool referenceReused = false;
    std::optional<double> fetchesMean, fetchesMedian, fetchesP99;
    /// Mean bytes read per ray (CompareResult::bytesPerRay); unset for methods that count none.
    std::optional<double> bytesPerRay;
    /// Share of the rays the probes answered alone (neither unresolved nor left to the exact
    /// fallback); unset for methods without probes.
    std::optional<double> coverage;
    /// Rays the probes left unknown, by the nearest probe's reason (RayCounts::unknownReasons;
    /// all zero for methods without probes).
    std::array<std::uint64_t, kUnknownReasons> unknownReasons{};
    int repeats = 0;
    double setupMs = 0;
    std::vector<PassTime> passes;  ///< in the order the renderer ran them, then "total"
    double passMedian(std::string_view name) const;
};

struct Skip {
    std::string scene, method, reason;
};

struct SceneReport {
    std::string name, description;
    std::size_t triangles = 0, mirrorPixels = 0;
    double referenceMs = 0.0;
    std::string referenceSource;  ///< "traced" or "cache"
    std::string referenceImage;   ///< data: URL
    /// Per method: the frame and error heatmap of its summary row (data: URLs).
    std::map<std::string, std::pair<std::string, std::string>> images;
};

/// The one (probe size, layers, budget) whose rows stand for a method in the summary, the
/// strips, the shaded table rows and the accuracy/cost plot.
struct SummaryKey {
    int probeSize = 0, layers = 0, probeBudget = 0;
    /// Rows without probes always; the others at this probe size, at these layers where the
    /// method traces them and at this budget where the placement used one.
    bool holds(const Row& r) const;
    /// "probe size 512², 4 layers, budget 4"
    std::string text() const;
};

/// Summary key of the lists run: the renderer's default probe size if run, else the nearest
/// (larger on a tie); the default layers and budget if run, else the first listed.
SummaryKey summaryKey(const BenchOptions& options);

struct SummaryLine {
    std::string method;
    int scenes = 0;
    double hitAccuracy = 0, falseHits = 0, reflectionMs = 0;
    std::optional<double> fetches, bytesPerRay, coverage;
};

/// Per method over the scenes it ran on, at the summary key: medians across scenes.
std::vector<SummaryLine> summarize(const std::vector<Row>& rows, const std::vector<std::string>& methods, const SummaryKey& key);
/// The summary as printed and written to summary.txt.
std::string summaryText(const std::vector<SummaryLine>& lines, const SummaryKey& key);

/// Everything a report is written from.
struct ReportInputs {
    const BenchOptions& options;
    const std::vector<std::string>& sceneArgs;  ///< the scenes as named (built-in, file, real:NAME)
    const std::vector<std::string>& methods;
    const std::vector<Row>& rows;
    const std::vector<SceneReport>& scenes;
    const std::vector<Skip>& skipped;
    const std::vector<SummaryLine>& summary;
    SummaryKey key;
    std::string glRenderer, timing, started, cpu;
    double wallSeconds = 0;
};

/// One row of results.json: the keys of `compare`'s metrics.json, then the bench's own.
nlohmann::json rowJson(const Row& r);
nlohmann::json resultsJson(const ReportInputs& in);
std::string resultsCsv(const std::vector<Row>& rows);
std::string resultsMarkdown(const ReportInputs& in);
std::string reportHtml(const ReportInputs& in);

}  // namespace cubetrace::cli::bench
