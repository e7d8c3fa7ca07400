#include "bench_plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <optional>
#include <set>
#include <sstream>

namespace cubetrace::cli::bench {

namespace {

// One colour per method, by its place in reflectionMethods(), so a method keeps its colour in
// every plot and every report (Okabe-Ito palette, safe for colour-blind readers, then greys).
std::string methodColor(const std::string& method) {
    static const char* kPalette[] = {"#0072B2", "#E69F00", "#009E73", "#D55E00", "#CC79A7",
                                     "#56B4E9", "#F0E442", "#000000", "#999999", "#6b4c9a"};
    const auto& all = reflectionMethods();
    for (std::size_t i = 0; i < all.size(); ++i)
        if (all[i].name == method) return kPalette[i % std::size(kPalette)];
    return "#777777";
}

struct Axis {
    std::string title;
    bool log = false;
    double min = 0, max = 1;
    std::vector<std::pair<double, std::string>> ticks;
};

struct Series {
    std::string name;
    std::vector<std::pair<glm::dvec2, std::string>> points;  ///< position, hover text
    bool line = true;
    std::string color = {};  ///< empty: the method's colour (methodColor of the name)
};

struct Plot {
    std::string title;
    Axis x, y;
    std::vector<Series> series;
    bool labelPoints = false;  ///< write the series name beside each point (scatter plots)
    double width = 560, height = 330, legendWidth = 150;  ///< pixels; the legend sits right of the axes
};

double axisFraction(const Axis& a, double v) {
    if (a.log) return (std::log(v) - std::log(a.min)) / (std::log(a.max) - std::log(a.min));
    return (v - a.min) / (a.max - a.min);
}

std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", v);
    return buf;
}

std::string svgPlot(const Plot& p) {
    constexpr double kLeft = 64, kTop = 34, kBottom = 52;
    const double kW = p.width, kH = p.height, kRight = p.legendWidth;
    const double pw = kW - kLeft - kRight, ph = kH - kTop - kBottom;
    const auto px = [&](double v) { return kLeft + pw * std::clamp(axisFraction(p.x, v), 0.0, 1.0); };
    const auto py = [&](double v) { return kTop + ph * (1.0 - std::clamp(axisFraction(p.y, v), 0.0, 1.0)); };
    std::ostringstream s;
    s << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\"" << kW << "\" height=\"" << kH
      << "\" viewBox=\"0 0 " << kW << " " << kH << "\" font-family=\"sans-serif\" font-size=\"11\">\n";
    s << "<rect x=\"0\" y=\"0\" width=\"" << kW << "\" height=\"" << kH << "\" fill=\"#fff\"/>\n";
    s << "<text x=\"" << kLeft << "\" y=\"18\" font-size=\"13\" font-weight=\"bold\">" << htmlEscape(p.title) << "</text>\n";
    for (const auto& [v, label] : p.x.ticks) {
        const double x = px(v);
        s << "<line x1=\"" << num(x) << "\" y1=\"" << kTop << "\" x2=\"" << num(x) << "\" y2=\"" << kTop + ph
          << "\" stroke=\"#e4e4e4\"/>\n";
        s << "<text x=\"" << num(x) << "\" y=\"" << kTop + ph + 15 << "\" text-anchor=\"middle\">" << htmlEscape(label)
          << "</text>\n";
    }
    for (const auto& [v, label] : p.y.ticks) {
        const double y = py(v);
        s << "<line x1=\"" << kLeft << "\" y1=\"" << num(y) << "\" x2=\"" << kLeft + pw << "\" y2=\"" << num(y)
          << "\" stroke=\"#e4e4e4\"/>\n";
        s << "<text x=\"" << kLeft - 6 << "\" y=\"" << num(y + 4) << "\" text-anchor=\"end\">" << htmlEscape(label)
          << "</text>\n";
    }
    s << "<rect x=\"" << kLeft << "\" y=\"" << kTop << "\" width=\"" << pw << "\" height=\"" << ph
      << "\" fill=\"none\" stroke=\"#888\"/>\n";
    s << "<text x=\"" << kLeft + pw / 2 << "\" y=\"" << kH - 12 << "\" text-anchor=\"middle\">" << htmlEscape(p.x.title)
      << "</text>\n";
    s << "<text transform=\"translate(16," << kTop + ph / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
      << htmlEscape(p.y.title) << "</text>\n";
    int legend = 0;
    struct Label {
        double x, y;  ///< the point labelled
        std::string text;
    };
    std::vector<Label> labels;
    for (const Series& se : p.series) {
        const std::string color = se.color.empty() ? methodColor(se.name) : se.color;
        if (se.line && se.points.size() > 1) {
            s << "<polyline fill=\"none\" stroke=\"" << color << "\" stroke-width=\"2\" points=\"";
            for (const auto& [pt, hover] : se.points) s << num(px(pt.x)) << "," << num(py(pt.y)) << " ";
            s << "\"/>\n";
        }
        for (const auto& [pt, hover] : se.points) {
            s << "<circle cx=\"" << num(px(pt.x)) << "\" cy=\"" << num(py(pt.y)) << "\" r=\"4\" fill=\"" << color
              << "\" stroke=\"#fff\"><title>" << htmlEscape(se.name + ": " + hover) << "</title></circle>\n";
            if (p.labelPoints) labels.push_back({px(pt.x), py(pt.y), se.name});
        }
        const double ly = kTop + 8 + 17 * legend++;
        s << "<rect x=\"" << kLeft + pw + 12 << "\" y=\"" << ly - 8 << "\" width=\"12\" height=\"10\" fill=\"" << color
          << "\"/><text x=\"" << kLeft + pw + 30 << "\" y=\"" << ly + 1 << "\">" << htmlEscape(se.name) << "</text>\n";
    }
    // Point labels beside their points, right or left and then further up or down, avoiding
    // every point and every label placed before (methods often tie at 100 %), inside the plot.
    struct Box {
        double x0, y0, x1, y1;
        bool overlaps(const Box& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
    };
    std::vector<Box> taken;
    for (const Label& l : labels) taken.push_back({l.x - 4, l.y - 4, l.x + 4, l.y + 4});
    for (const Label& l : labels) {
        const double w = 6.2 * double(l.text.size()), hgt = 11.0;
        std::optional<Box> chosen;
        for (int k = 0; k < 24 && !chosen; ++k) {
            const double dy = hgt * double((k / 2 + 1) / 2) * ((k / 2) % 2 ? 1.0 : -1.0);
            const double x0 = k % 2 == 0 ? l.x + 7 : l.x - 7 - w;
            const Box b{x0, l.y - hgt / 2 + dy, x0 + w, l.y + hgt / 2 + dy};
            if (b.x0 < kLeft || b.x1 > kLeft + pw || b.y0 < kTop || b.y1 > kTop + ph) continue;
            if (std::none_of(taken.begin(), taken.end(), [&](const Box& t) { return t.overlaps(b); })) chosen = b;
        }
        if (!chosen) chosen = Box{l.x + 7, l.y - hgt / 2, l.x + 7 + w, l.y + hgt / 2};  // crowded: overlap rather than drop
        taken.push_back(*chosen);
        // A label moved off its point's line gets a leader line back to the point.
        const double cy = 0.5 * (chosen->y0 + chosen->y1);
        if (std::abs(cy - l.y) > 0.5 * hgt) {
            const double ex = chosen->x0 > l.x ? chosen->x0 - 1 : chosen->x1 + 1;
            s << "<line x1=\"" << num(l.x) << "\" y1=\"" << num(l.y) << "\" x2=\"" << num(ex) << "\" y2=\"" << num(cy)
              << "\" stroke=\"" << methodColor(l.text) << "\" stroke-width=\"0.8\"/>\n";
        }
        s << "<text x=\"" << num(chosen->x0) << "\" y=\"" << num(chosen->y1 - 2) << "\" fill=\"#333\">"
          << htmlEscape(l.text) << "</text>\n";
    }
    s << "</svg>";
    return s.str();
}

// Ticks at 1, 2 and 5 times the powers of ten inside [lo, hi].
std::vector<std::pair<double, std::string>> logTicks(double lo, double hi, const std::string& unit) {
    std::vector<std::pair<double, std::string>> t;
    for (int e = int(std::floor(std::log10(lo))); e <= int(std::ceil(std::log10(hi))); ++e)
        for (double m : {1.0, 2.0, 5.0}) {
            const double v = m * std::pow(10.0, e);
            if (v < lo || v > hi) continue;
            char buf[32];
            std::snprintf(buf, sizeof buf, "%g%s", v, unit.c_str());
            t.emplace_back(v, buf);
        }
    return t;
}

// About five round ticks from 0 to at least hi.
std::pair<double, std::vector<std::pair<double, std::string>>> linearTicks(double hi) {
    if (!(hi > 0)) hi = 1;
    const double raw = hi / 5.0, mag = std::pow(10.0, std::floor(std::log10(raw)));
    const double step = raw / mag <= 1 ? mag : raw / mag <= 2 ? 2 * mag : raw / mag <= 5 ? 5 * mag : 10 * mag;
    const double top = std::ceil(hi / step) * step;
    std::vector<std::pair<double, std::string>> t;
    for (double v = 0; v <= top + step * 0.5; v += step) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%g", v);
        t.emplace_back(v, buf);
    }
    return {top, t};
}

}  // namespace

std::string fetchPlot(const std::string& scene, const std::vector<Row>& rows, const std::vector<std::string>& methods,
                      const std::vector<int>& probeSizes, const SummaryKey& key, std::vector<std::string>& noFetches) {
    Plot p;
    p.title = "Texture fetches per ray vs probe resolution";
    p.x.title = "probe face resolution (texels, log scale)";
    p.x.log = true;
    const auto [lo, hi] = std::minmax_element(probeSizes.begin(), probeSizes.end());
    p.x.min = *lo / 1.25;
    p.x.max = *hi * 1.25;
    for (int s : probeSizes) p.x.ticks.emplace_back(s, probeLabel(s));
    p.y.title = "fetches per ray (mean)";
    double top = 0, bottom = 1e300;
    for (const std::string& m : methods) {
        Series se{m, {}, true};
        bool ran = false;
        for (const Row& r : rows) {
            if (r.scene != scene || r.method != m) continue;
            ran = true;
            if (!r.fetchesMean || r.probeSize <= 0) continue;
            // Probe size on the axis: the other sweeps held at the summary's layers and budget.
            if (!SummaryKey{r.probeSize, key.layers, key.probeBudget}.holds(r)) continue;
            se.points.push_back({{double(r.probeSize), *r.fetchesMean},
                                 probeLabel(r.probeSize) + ": " + fixed(*r.fetchesMean, 1) + " mean, " +
                                     fixed(*r.fetchesP99, 0) + " p99"});
            top = std::max(top, *r.fetchesMean);
            bottom = std::min(bottom, *r.fetchesMean);
        }
        if (!se.points.empty())
            p.series.push_back(std::move(se));
        else if (ran)
            noFetches.push_back(m);
    }
    if (p.series.empty()) return {};
    if (bottom > 0 && top / bottom > 20) {
        // A hierarchy's dozen fetches and a texel walk's thousands in one plot: log scale.
        p.y.title = "fetches per ray (mean, log scale)";
        p.y.log = true;
        p.y.min = std::pow(10.0, std::floor(std::log10(bottom / 1.2)));
        p.y.max = std::pow(10.0, std::ceil(std::log10(top * 1.2)));
        p.y.ticks = logTicks(p.y.min, p.y.max, "");
    } else {
        auto [yTop, yTicks] = linearTicks(top * 1.05);
        p.y.max = yTop;
        p.y.ticks = yTicks;
    }
    return svgPlot(p);
}

std::string costPlot(const std::string& scene, const std::vector<Row>& rows, const std::vector<std::string>& methods,
                     const SummaryKey& key) {
    Plot p;
    p.title = "Hit accuracy vs reflection time";
    p.x.title = "reflection pass, median ms (log scale)";
    p.x.log = true;
    p.y.title = "hit accuracy";
    // A little room beyond 0 and 100 %, so points there do not sit on the frame.
    p.y.min = -0.04;
    p.y.max = 1.04;
    for (int k = 0; k <= 4; ++k) p.y.ticks.emplace_back(0.25 * k, std::to_string(25 * k) + " %");
    double lo = 1e300, hi = 0;
    for (const std::string& m : methods)
        for (const Row& r : rows) {
            if (r.scene != scene || r.method != m || !key.holds(r)) continue;
            // A log axis cannot show 0 ms: a pass that took no measurable time sits at the left edge.
            const double t = std::max(r.passMedian("reflection"), 1e-3);
            lo = std::min(lo, t);
            hi = std::max(hi, t);
            p.series.push_back({m,
                                {{{t, r.hitAccuracy},
                                  ms(t) + " ms, " + percent(r.hitAccuracy, 2) + (r.probeSize ? ", probe " + probeLabel(r.probeSize) : "")}},
                                false});
        }
    if (p.series.empty()) return {};
    p.labelPoints = true;
    // At least a decade wide, with room on both sides of the extreme points.
    p.x.min = std::pow(10.0, std::floor(std::log10(lo / 1.3)));
    p.x.max = std::pow(10.0, std::ceil(std::log10(hi * 1.3)));
    if (p.x.max <= p.x.min * 10) p.x.max = p.x.min * 10;
    p.x.ticks = logTicks(p.x.min, p.x.max, "");
    return svgPlot(p);
}


// ---- coverage and fetches against probe layers -------------------------------------------------

namespace {

// The rows of one method at the summary probe size whose layers the method traced, by budget.
struct LayerSeries {
    std::optional<int> budget;
    std::string source;
    std::vector<const Row*> rows;  ///< by layers, ascending
};

std::vector<LayerSeries> layerSeries(const std::string& scene, const std::vector<Row>& rows, const std::string& method,
                                     const SummaryKey& key) {
    std::vector<LayerSeries> out;
    for (const Row& r : rows) {
        if (r.scene != scene || r.method != method || !r.tracesLayers || r.probeSize != key.probeSize) continue;
        auto it = std::find_if(out.begin(), out.end(), [&](const LayerSeries& s) { return s.budget == r.probeBudget; });
        if (it == out.end()) it = out.insert(out.end(), LayerSeries{r.probeBudget, r.probeSource, {}});
        it->rows.push_back(&r);
    }
    std::sort(out.begin(), out.end(), [](const LayerSeries& a, const LayerSeries& b) { return a.budget < b.budget; });
    for (LayerSeries& s : out)
        std::sort(s.rows.begin(), s.rows.end(), [](const Row* a, const Row* b) { return a->layers < b->layers; });
    return out;
}

std::set<int> layerCounts(const std::vector<LayerSeries>& series) {
    std::set<int> n;
    for (const LayerSeries& s : series)
        for (const Row* r : s.rows) n.insert(r->layers);
    return n;
}

// A budget keeps its colour in both plots (a sequential blue-to-orange ramp, budget 1..8); the
// scene's own or explicit probes, which no budget placed, are black.
std::string budgetColor(const std::optional<int>& budget) {
    static const char* kRamp[] = {"#08519c", "#3182bd", "#6baed6", "#31a354", "#a1d99b", "#fdae6b", "#e6550d", "#a63603"};
    if (!budget) return "#000000";
    return kRamp[std::clamp(*budget - 1, 0, int(std::size(kRamp)) - 1)];
}

std::string seriesName(const LayerSeries& s) {
    if (s.budget) return "budget " + std::to_string(*s.budget);
    return s.source == "probes" ? "--probes" : s.source + " probes";
}

Axis layersAxis(const std::set<int>& counts) {
    Axis x;
    x.title = "depth layers per probe texel";
    x.min = *counts.begin() - 0.4;
    x.max = *counts.rbegin() + 0.4;
    for (int n : counts) x.ticks.emplace_back(n, std::to_string(n));
    return x;
}

}  // namespace

std::string layerPlotMethod(const std::string& scene, const std::vector<Row>& rows, const std::vector<std::string>& methods,
                            const SummaryKey& key) {
    std::vector<std::string> order = {std::string(kDefaultMethod)};
    for (const std::string& m : methods)
        if (m != kDefaultMethod) order.push_back(m);
    for (const std::string& m : order)
        if (std::find(methods.begin(), methods.end(), m) != methods.end() &&
            layerCounts(layerSeries(scene, rows, m, key)).size() >= 2)
            return m;
    return {};
}

std::string coverageLayersPlot(const std::string& scene, const std::vector<Row>& rows, const std::string& method,
                               const SummaryKey& key) {
    const std::vector<LayerSeries> series = layerSeries(scene, rows, method, key);
    const std::set<int> counts = layerCounts(series);
    if (counts.size() < 2) return {};
    Plot p;
    p.title = "Coverage vs probe layers (" + method + ", " + probeLabel(key.probeSize) + ")";
    p.x = layersAxis(counts);
    p.y.title = "coverage";
    p.y.min = -0.04;  // room beyond 0 and 100 %, as in the accuracy plot
    p.y.max = 1.04;
    for (int k = 0; k <= 4; ++k) p.y.ticks.emplace_back(0.25 * k, std::to_string(25 * k) + " %");
    for (const LayerSeries& s : series) {
        Series se{seriesName(s), {}, true, budgetColor(s.budget)};
        for (const Row* r : s.rows)
            if (r->coverage)
                se.points.push_back({{double(r->layers), *r->coverage},
                                     layersLabel(r->layers) + ": " + percent(*r->coverage, 1) + " coverage, " +
                                         std::to_string(r->probes.size()) + " probes"});
        if (!se.points.empty()) p.series.push_back(std::move(se));
    }
    if (p.series.empty()) return {};
    return svgPlot(p);
}

std::string fetchLayersPlot(const std::string& scene, const std::vector<Row>& rows, const std::string& method,
                            const SummaryKey& key) {
    const std::vector<LayerSeries> series = layerSeries(scene, rows, method, key);
    const std::set<int> counts = layerCounts(series);
    if (counts.size() < 2) return {};
    Plot p;
    p.title = "Fetches per ray vs layers";
    p.width = 400;
    p.height = 330;
    p.legendWidth = 100;
    p.x = layersAxis(counts);
    p.y.title = "fetches per ray (mean)";
    double top = 0;
    for (const LayerSeries& s : series) {
        Series se{seriesName(s), {}, true, budgetColor(s.budget)};
        for (const Row* r : s.rows)
            if (r->fetchesMean) {
                se.points.push_back({{double(r->layers), *r->fetchesMean},
                                     layersLabel(r->layers) + ": " + fixed(*r->fetchesMean, 1) + " mean, " +
                                         fixed(*r->fetchesP99, 0) + " p99"});
                top = std::max(top, *r->fetchesMean);
            }
        if (!se.points.empty()) p.series.push_back(std::move(se));
    }
    if (p.series.empty()) return {};
    auto [yTop, yTicks] = linearTicks(top * 1.05);
    p.y.max = yTop;
    p.y.ticks = yTicks;
    return svgPlot(p);
}

}  // namespace cubetrace::cli::bench
