// The SVG plots of report.html: inline, self-contained, one colour per method (or per probe
// budget) across every plot of a report.
#pragma once

#include <string>
#include <vector>

#include "bench_report.h"

namespace cubetrace::cli::bench {

/// Texture fetches per ray against probe resolution, one line per method that counts fetches,
/// at the summary key's layers and budget. Methods that ran but count none go to `noFetches`.
/// Empty when no method here counts fetches.
std::string fetchPlot(const std::string& scene, const std::vector<Row>& rows, const std::vector<std::string>& methods,
                      const std::vector<int>& probeSizes, const SummaryKey& key, std::vector<std::string>& noFetches);

/// Hit accuracy against the reflection pass's time, one point per method, at the summary key.
std::string costPlot(const std::string& scene, const std::vector<Row>& rows, const std::vector<std::string>& methods,
                     const SummaryKey& key);

/// The method whose rows the layer plots show: `cubetrace` if it traced layers here, else the
/// first of `methods` that did; empty if none did at two or more layer counts.
std::string layerPlotMethod(const std::string& scene, const std::vector<Row>& rows, const std::vector<std::string>& methods,
                            const SummaryKey& key);

/// Coverage (0..100 %) against probe layers, one line per probe budget, for `method` at the
/// summary probe size; and the smaller companion, fetches per ray against layers. Each is empty
/// where fewer than two layer counts ran.
std::string coverageLayersPlot(const std::string& scene, const std::vector<Row>& rows, const std::string& method,
                               const SummaryKey& key);
std::string fetchLayersPlot(const std::string& scene, const std::vector<Row>& rows, const std::string& method,
                            const SummaryKey& key);

}  // namespace cubetrace::cli::bench
