// The bench's writers: summary, results.json / .csv / .md and report.html. docs/bench.md
// describes every file and column.
#include "bench_report.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <sstream>
#include <thread>

#include <cubetrace/image_io.h>

#include "bench_plots.h"
#include "tool_args.h"

namespace cubetrace::cli::bench {

using Json = nlohmann::json;

namespace {

// RFC 4180: quote a field that holds a comma, quote or line break; double inner quotes.
std::string csvField(const std::string& s) {
    if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
    std::string out = "\"";
    for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
}

std::string base64(std::string_view bytes) {
    static constexpr char kDigits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    for (std::size_t i = 0; i < bytes.size(); i += 3) {
        const std::uint32_t a = std::uint8_t(bytes[i]);
        const std::uint32_t b = i + 1 < bytes.size() ? std::uint8_t(bytes[i + 1]) : 0u;
        const std::uint32_t c = i + 2 < bytes.size() ? std::uint8_t(bytes[i + 2]) : 0u;
        const std::uint32_t v = (a << 16) | (b << 8) | c;
        out += kDigits[(v >> 18) & 63];
        out += kDigits[(v >> 12) & 63];
        out += i + 1 < bytes.size() ? kDigits[(v >> 6) & 63] : '=';
        out += i + 2 < bytes.size() ? kDigits[v & 63] : '=';
    }
    return out;
}

const int kSummaryProbeSize = RenderOptions{}.probeSize;  // the renderer's default (512)

}  // namespace

// ---- formatting ------------------------------------------------------------------------------

double median(std::vector<double> v) {
    if (v.empty()) return std::nan("");
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string htmlEscape(std::string_view s) {
    std::string out;
    for (char c : s) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            default: out += c;
        }
    }
    return out;
}

std::string pngDataUrl(const Image& image) { return "data:image/png;base64," + base64(encodePng(image)); }

std::string fixed(double v, int digits) {
    if (std::isnan(v)) return "–";
    if (std::isinf(v)) return v > 0 ? "∞" : "−∞";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, v);
    return buf;
}

// Milliseconds with three significant digits, so 0.0123 and 1234 both read well.
std::string ms(double v) {
    if (!std::isfinite(v)) return fixed(v, 0);
    const double a = std::abs(v);
    return fixed(v, a >= 100 ? 0 : a >= 10 ? 1 : a >= 1 ? 2 : 3);
}

std::string percent(double v, int digits) {
    if (!std::isfinite(v)) return fixed(v, 0);
    // A share that rounding would show as 0 or as all of them says so: one false hit in 100k
    // rays is not "0.00 %", nor is one miss "100.00 %".
    const double unit = std::pow(10.0, -digits), p = 100.0 * v;
    if (v > 0.0 && p < 0.5 * unit) return "< " + fixed(unit, digits) + " %";
    if (v < 1.0 && p >= 100.0 - 0.5 * unit) return "> " + fixed(100.0 - unit, digits) + " %";
    return fixed(p, digits) + " %";
}

std::string clockTime(double seconds) {
    const long s = std::lround(std::max(0.0, seconds));
    char buf[32];
    if (s >= 3600)
        std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
    else
        std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
    return buf;
}

std::string probeLabel(int size) { return size > 0 ? std::to_string(size) + "²" : "–"; }

std::string budgetLabel(const std::optional<int>& b) { return b ? std::to_string(*b) : "–"; }

std::string layersLabel(int n) { return std::to_string(n) + (n == 1 ? " layer" : " layers"); }

// ---- rows and the summary key ----------------------------------------------------------------

double Row::passMedian(std::string_view name) const {
    for (const PassTime& p : passes)
        if (p.name == name) return p.median;
    return std::nan("");
}

bool SummaryKey::holds(const Row& r) const {
    if (r.probeSize == 0) return true;
    return r.probeSize == probeSize && (!r.tracesLayers || r.layers == layers) &&
           (!r.probeBudget || *r.probeBudget == probeBudget);
}

std::string SummaryKey::text() const {
    return "probe size " + probeLabel(probeSize) + ", " + layersLabel(layers) + ", budget " + std::to_string(probeBudget);
}

SummaryKey summaryKey(const BenchOptions& o) {
    SummaryKey k;
    k.probeSize = o.probeSizes.front();
    for (int s : o.probeSizes) {
        const int d = std::abs(s - kSummaryProbeSize), bd = std::abs(k.probeSize - kSummaryProbeSize);
        if (d < bd || (d == bd && s > k.probeSize)) k.probeSize = s;
    }
    const auto defaultOrFirst = [](const std::vector<int>& list, int def) {
        return std::find(list.begin(), list.end(), def) != list.end() ? def : list.front();
    };
    k.layers = defaultOrFirst(o.layers, kDefaultProbeLayers);
    k.probeBudget = defaultOrFirst(o.probeBudgets, kDefaultProbeBudget);
    return k;
}

// The keys of `cubetrace compare`'s metrics.json (time_ms holds the median of the timed
// frames), then what only the bench knows.
Json rowJson(const Row& r) {
    Json j = r.metrics;
    Json median = Json::object(), lo = Json::object(), hi = Json::object(), samples = Json::object();
    for (const PassTime& p : r.passes) {
        median[p.name] = numberOrNull(p.median);
        lo[p.name] = numberOrNull(p.min);
        hi[p.name] = numberOrNull(p.max);
        samples[p.name] = p.samples;
    }
    j["layers"] = r.layers;
    j["probe_count"] = r.probes.size();
    j["probe_budget"] = r.probeBudget ? Json(*r.probeBudget) : Json(nullptr);
    j["probe_source"] = r.probeSource.empty() ? Json(nullptr) : Json(r.probeSource);
    j["coverage"] = optionalNumber(r.coverage);
    j["unknown_reasons"] = unknownReasonsJson(r.unknownReasons);
    j["time_ms"] = median;  // over the timed frames, not the compared frame's own
    j["repeats"] = r.repeats;
    j["time_ms_min"] = lo;
    j["time_ms_max"] = hi;
    j["time_ms_samples"] = samples;
    j["setup_ms"] = r.setupMs;
    j["reference_reused"] = r.referenceReused;
    return j;
}

// ---- summary ---------------------------------------------------------------------------------

std::vector<SummaryLine> summarize(const std::vector<Row>& rows, const std::vector<std::string>& methods, const SummaryKey& key) {
    std::vector<SummaryLine> out;
    for (const std::string& m : methods) {
        std::vector<double> acc, fh, refl, fetch, bytes, cover;
        for (const Row& r : rows) {
            // A frame without a mirror pixel traced no ray: its 0 % says nothing of the method.
            if (r.method != m || !key.holds(r) || r.mirrorPixels == 0) continue;
            acc.push_back(r.hitAccuracy);
            fh.push_back(r.falseHits);
            refl.push_back(r.passMedian("reflection"));
            if (r.fetchesMean) fetch.push_back(*r.fetchesMean);
            if (r.bytesPerRay) bytes.push_back(*r.bytesPerRay);
            if (r.coverage) cover.push_back(*r.coverage);
        }
        if (acc.empty()) continue;
        SummaryLine s{m, int(acc.size()), median(acc), median(fh), median(refl), std::nullopt, std::nullopt, std::nullopt};
        if (!fetch.empty()) s.fetches = median(fetch);
        if (!bytes.empty()) s.bytesPerRay = median(bytes);
        if (!cover.empty()) s.coverage = median(cover);
        out.push_back(s);
    }
    return out;
}

std::string summaryText(const std::vector<SummaryLine>& lines, const SummaryKey& key) {
    std::string s;
    char buf[256];
    std::snprintf(buf, sizeof buf, "%-18s %6s %12s %11s %10s %12s %10s %14s\n", "method", "scenes", "hit acc.", "false hits",
                  "coverage", "fetches/ray", "bytes/ray", "reflection ms");
    s += buf;
    for (const SummaryLine& l : lines) {
        std::snprintf(buf, sizeof buf, "%-18s %6d %12s %11s %10s %12s %10s %14s\n", l.method.c_str(), l.scenes,
                      percent(l.hitAccuracy, 2).c_str(), percent(l.falseHits, 2).c_str(),
                      l.coverage ? percent(*l.coverage, 1).c_str() : "–", l.fetches ? fixed(*l.fetches, 1).c_str() : "–",
                      l.bytesPerRay ? fixed(*l.bytesPerRay, 0).c_str() : "–", ms(l.reflectionMs).c_str());
        s += buf;
    }
    s += "(medians over the scenes each method ran on; for methods with probes at " + key.text() +
         "; coverage: rays the probes answered alone; bytes/ray: probe texels and BVH records read, no cache)\n";
    return s;
}

// ---- results.json ----------------------------------------------------------------------------

Json resultsJson(const ReportInputs& in) {
    const BenchOptions& o = in.options;
    Json probes = Json::array();
    for (const glm::vec3& p : o.probes) probes.push_back({p.x, p.y, p.z});
    Json j;
    j["version"] = CUBETRACE_VERSION;
    j["started"] = in.started;
    j["wall_s"] = in.wallSeconds;
    j["command"] = o.commandLine;
    j["gl_renderer"] = in.glRenderer;
    j["timing"] = in.timing;
    j["cpu"] = in.cpu;
    j["cpu_threads"] = std::thread::hardware_concurrency();
    j["options"] = {{"scenes", in.sceneArgs},
                    {"methods", in.methods},
                    {"width", o.width},
                    {"height", o.height},
                    {"probe_sizes", o.probeSizes},
                    {"layers", o.layers},
                    {"probe_budgets", o.probeBudgets},
                    {"sweep_scenes", o.sweepScenes},
                    {"repeat", o.repeat},
                    {"bounces", o.bounces},
                    {"self", o.self},
                    {"unresolved", o.unresolved},
                    {"path", o.path},
                    {"placement", o.placement},
                    {"probes", probes},
                    {"summary_probe_size", in.key.probeSize},
                    {"summary_layers", in.key.layers},
                    {"summary_probe_budget", in.key.probeBudget}};
    j["scenes"] = Json::array();
    for (const SceneReport& r : in.scenes)
        j["scenes"].push_back({{"scene", r.name},
                               {"description", r.description},
                               {"triangles", r.triangles},
                               {"mirror_pixels", r.mirrorPixels},
                               {"reference_ms", r.referenceMs},
                               {"reference_source", r.referenceSource}});
    j["rows"] = Json::array();
    for (const Row& r : in.rows) j["rows"].push_back(rowJson(r));
    j["skipped"] = Json::array();
    for (const Skip& k : in.skipped) j["skipped"].push_back({{"scene", k.scene}, {"method", k.method}, {"reason", k.reason}});
    j["summary"] = Json::array();
    for (const SummaryLine& l : in.summary)
        j["summary"].push_back({{"method", l.method},
                                {"scenes", l.scenes},
                                {"hit_accuracy", l.hitAccuracy},
                                {"false_hits", l.falseHits},
                                {"fetches_mean", optionalNumber(l.fetches)},
                                {"bytes_per_ray", optionalNumber(l.bytesPerRay)},
                                {"coverage", optionalNumber(l.coverage)},
                                {"reflection_ms", numberOrNull(l.reflectionMs)}});
    return j;
}

// ---- results.csv / results.md ----------------------------------------------------------------

namespace {

std::vector<std::string> passNames(const std::vector<Row>& rows) {
    std::vector<std::string> names;
    for (const Row& r : rows)
        for (const PassTime& p : r.passes)
            if (p.name != "total" && std::find(names.begin(), names.end(), p.name) == names.end()) names.push_back(p.name);
    names.push_back("total");
    return names;
}

std::string numberCell(const Json& v) { return v.is_null() ? std::string() : v.is_string() ? v.get<std::string>() : v.dump(); }

// "4 layers" where the method traces them, "1 (reads one)" for methods that read layer 0 only.
std::string layersCell(const Row& r) {
    if (r.probeSize == 0) return "–";
    return r.tracesLayers ? std::to_string(r.layers) : std::to_string(r.layers) + "*";
}

}  // namespace

std::string resultsCsv(const std::vector<Row>& rows) {
    const std::vector<std::string> passes = passNames(rows);
    static const char* kScalar[] = {"scene", "method", "width", "height", "probe_size", "layers", "probe_budget",
                                    "probe_count", "probe_source", "probes", "probes_baked", "faces_baked", "probe_bytes",
                                    "mirror_pixels", "triangles", "timing", "gl_renderer", "version", "bounces",
                                    "hit_accuracy", "hit_accuracy_strict", "false_hits", "missed_hits", "unresolved", "mae",
                                    "psnr_db", "ssim", "reference_ms", "reference_rays_per_second", "fetches_mean",
                                    "fetches_median", "fetches_p99", "bytes_per_ray", "coverage", "repeats", "setup_ms",
                                    "reference_reused"};
    std::string out;
    for (const char* k : kScalar) out += std::string(out.empty() ? "" : ",") + k;
    for (const std::string& p : passes) out += ",time_ms_" + p + ",time_ms_" + p + "_min,time_ms_" + p + "_max";
    out += "\n";
    for (const Row& r : rows) {
        const Json j = rowJson(r);
        std::string line;
        for (const char* k : kScalar) {
            std::string cell;
            if (std::string_view(k) == "probes") {
                // "x y z;x y z": one field, no commas to quote.
                for (const glm::vec3& p : r.probes) {
                    char buf[96];
                    std::snprintf(buf, sizeof buf, "%s%g %g %g", cell.empty() ? "" : ";", double(p.x), double(p.y), double(p.z));
                    cell += buf;
                }
            } else if (j[k].is_boolean()) {
                cell = j[k].get<bool>() ? "true" : "false";
            } else {
                cell = numberCell(j[k]);
            }
            if (!line.empty()) line += ',';
            line += csvField(cell);
        }
        for (const std::string& p : passes)
            for (const char* which : {"time_ms", "time_ms_min", "time_ms_max"}) {
                line += ',';
                line += j[which].contains(p) ? numberCell(j[which][p]) : std::string();
            }
        out += line + "\n";
    }
    return out;
}

std::string resultsMarkdown(const ReportInputs& in) {
    std::string s = "| method | scenes | median hit accuracy | false hits | coverage | fetches / ray | bytes / ray | reflection ms |\n"
                    "|---|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const SummaryLine& l : in.summary)
        s += "| `" + l.method + "` | " + std::to_string(l.scenes) + " | " + percent(l.hitAccuracy, 2) + " | " +
             percent(l.falseHits, 2) + " | " + (l.coverage ? percent(*l.coverage, 1) : "–") + " | " +
             (l.fetches ? fixed(*l.fetches, 1) : "–") + " | " + (l.bytesPerRay ? fixed(*l.bytesPerRay, 0) : "–") + " | " +
             ms(l.reflectionMs) + " |\n";
    s += "\nMedians over the scenes each method ran on, at " + in.key.text() +
         " (methods without probes have one row per scene). Coverage: share of the rays the probes answered alone "
         "(`--unresolved " + in.options.unresolved + "`). Bytes / ray: probe texels and BVH records each ray read, "
         "every read counted, no cache (docs/accuracy.md).\n";
    // Then one table per scene: every row, times as medians of the timed frames.
    const std::vector<std::string> passes = passNames(in.rows);
    for (const SceneReport& sc : in.scenes) {
        s += "\n### " + sc.name + "\n\n" + sc.description + "; " + std::to_string(sc.triangles) + " triangles, " +
             std::to_string(sc.mirrorPixels) + " mirror pixels.\n\n";
        s += "| method | probe | layers | budget | probes | hit acc. | strict | false hits | missed | unresolved | coverage | MAE | "
             "PSNR dB | fetches mean / p99 | bytes / ray |";
        for (const std::string& p : passes) s += " " + p + " ms |";
        s += "\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|";
        for (std::size_t i = 0; i < passes.size(); ++i) s += "---:|";
        s += "\n";
        bool blind = false;
        for (const Row& r : in.rows) {
            if (r.scene != sc.name) continue;
            blind |= r.probeSize > 0 && !r.tracesLayers;
            s += "| `" + r.method + "` | " + probeLabel(r.probeSize) + " | " + layersCell(r) + " | " +
                 budgetLabel(r.probeBudget) + " | " + (r.probeSize ? std::to_string(r.probes.size()) : "–") + " | " +
                 percent(r.hitAccuracy, 2) + " | " + percent(r.hitAccuracyStrict, 2) + " | " + percent(r.falseHits, 2) +
                 " | " + percent(r.missedHits, 2) + " | " + percent(r.unresolved, 2) + " | " + (r.coverage ? percent(*r.coverage, 1) : "–") + " | " +
                 fixed(r.mae, 2) + " | " + fixed(r.psnr, 1) + " | " +
                 (r.fetchesMean ? fixed(*r.fetchesMean, 1) + " / " + fixed(*r.fetchesP99, 0) : "–") + " | " +
                 (r.bytesPerRay ? fixed(*r.bytesPerRay, 0) : "–") + " |";
            // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on `" " + std::string` here.
            for (const std::string& p : passes) {
                s += ' ';
                s += ms(r.passMedian(p));
                s += " |";
            }
            s += "\n";
        }
        if (blind) s += "\n\\* the method reads one layer whatever `--layers` says: run once per probe size and budget.\n";
        for (const Skip& k : in.skipped)
            if (k.scene == sc.name) s += "\nNot run: `" + k.method + "` — " + k.reason + "\n";
    }
    return s;
}

// ---- report.html -------------------------------------------------------------------------------

namespace {

constexpr const char* kCss = R"(
body { font: 14px/1.45 system-ui, -apple-system, "Segoe UI", sans-serif; color: #222; margin: 24px 32px; max-width: 1500px; }
h1 { font-size: 24px; margin: 0 0 6px; } h2 { font-size: 19px; margin: 34px 0 6px; border-bottom: 1px solid #ddd; padding-bottom: 4px; }
h3 { font-size: 15px; margin: 18px 0 6px; }
.meta { color: #555; font-size: 13px; } .meta td { padding: 1px 12px 1px 0; } .note { color: #666; font-size: 12.5px; }
.tablewrap { overflow-x: auto; }
table.data { border-collapse: collapse; font-size: 12px; margin: 6px 0; }
table.data th, table.data td { border: 1px solid #ddd; padding: 2px 5px; text-align: right; white-space: nowrap; }
table.data th { text-align: center; font-weight: 600; }
table.data th { background: #f3f3f3; } table.data td.l, table.data th.l { text-align: left; }
table.data tr.sum td { background: #eef4fb; } .spread { color: #999; font-size: 11px; }
.strip { overflow-x: auto; } .strip table { border-collapse: collapse; }
.strip td { vertical-align: top; padding: 0 6px 8px 0; text-align: center; font-size: 12px; }
.strip img { width: var(--thumb); height: auto; image-rendering: pixelated; display: block; border: 1px solid #ccc; cursor: zoom-in; }
.strip img.big { width: auto; min-width: 320px; cursor: zoom-out; }
.strip .cap { max-width: var(--thumb); margin: 2px auto 0; overflow-wrap: anywhere; } .strip .acc { color: #555; }
.na { width: var(--thumb); height: var(--thumb); border: 1px dashed #bbb; color: #888; display: flex; align-items: center;
      justify-content: center; font-size: 11.5px; padding: 6px; box-sizing: border-box; }
.legend span { display: inline-block; width: 12px; height: 12px; vertical-align: -2px; margin: 0 4px 0 12px; border: 1px solid #999; }
.plots { display: flex; flex-wrap: wrap; gap: 16px; } .plots svg { border: 1px solid #ddd; } .plots.layers { margin-top: 16px; }
code { background: #f3f3f3; padding: 0 3px; border-radius: 3px; }
)";

std::string imgCell(const std::string& url, const std::string& alt) {
    return "<img src=\"" + url + "\" alt=\"" + htmlEscape(alt) + "\" title=\"" + htmlEscape(alt) + " (click to zoom)\">";
}

}  // namespace

std::string reportHtml(const ReportInputs& in) {
    std::ostringstream h;
    const std::vector<std::string> passes = passNames(in.rows);
    // Thumbnails share about 1300 px between the reference and the methods, within reason.
    const int thumb = std::clamp(1300 / int(in.methods.size() + 1) - 8, 110, 220);
    h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>cubetrace bench</title>\n<style>"
      << kCss << ":root { --thumb: " << thumb << "px; }\n</style></head><body>\n";
    h << "<h1>cubetrace bench</h1>\n<table class=\"meta\">";
    const auto meta = [&](const std::string& k, const std::string& v) {
        h << "<tr><td>" << htmlEscape(k) << "</td><td>" << htmlEscape(v) << "</td></tr>";
    };
    meta("run", in.started + ", " + fixed(in.wallSeconds, 1) + " s wall");
    meta("cubetrace", CUBETRACE_VERSION);
    meta("GL renderer", in.glRenderer);
    meta("CPU", in.cpu + " (" + std::to_string(std::thread::hardware_concurrency()) + " threads)");
    meta("timing", in.timing + ", median of " + std::to_string(in.options.repeat) + " frames after a warm-up frame");
    std::string sizes;
    for (int s : in.options.probeSizes) sizes += (sizes.empty() ? "" : ", ") + probeLabel(s);
    std::string layers, budgets;
    for (int n : in.options.layers) layers += (layers.empty() ? "" : ", ") + std::to_string(n);
    for (int b : in.options.probeBudgets) budgets += (budgets.empty() ? "" : ", ") + std::to_string(b);
    meta("frame", std::to_string(in.options.width) + "×" + std::to_string(in.options.height) + ", probes " + sizes +
                      ", layers " + layers + ", budgets " + budgets + ", bounces " + std::to_string(in.options.bounces));
    meta("tracing", "--placement " + in.options.placement +
                        (in.options.probes.empty() ? "" : " --probes (" + std::to_string(in.options.probes.size()) + ")") +
                        ", --unresolved " + in.options.unresolved + ", --self " + in.options.self + ", --path " + in.options.path);
    meta("command", in.options.commandLine);
    h << "</table>\n";

    h << "<h2>Summary</h2>\n<p class=\"note\">Per method, medians over the scenes it ran on, for methods with probes at "
      << htmlEscape(in.key.text())
      << ". Hit accuracy: share of mirror rays whose final hit lies within 1 % of the ray "
         "length of the Embree reference hit (status agreeing). False hits: a hit reported where the reference hit "
         "something else or nothing. Coverage: share of the rays the probes answered alone (neither unresolved nor "
         "left to the exact fallback). Fetches: texture fetches per ray, counted by the tracing methods. Bytes: "
         "what each ray read, probe texels and BVH records, every read counted (no cache), mean per ray.</p>\n";
    h << "<table class=\"data\"><tr><th class=\"l\">method</th><th>scenes</th><th>hit accuracy</th><th>false hits</th>"
         "<th>coverage</th><th>fetches / ray</th><th>bytes / ray</th><th>reflection ms</th></tr>\n";
    for (const SummaryLine& l : in.summary)
        h << "<tr><td class=\"l\"><code>" << htmlEscape(l.method) << "</code></td><td>" << l.scenes << "</td><td>"
          << percent(l.hitAccuracy, 2) << "</td><td>" << percent(l.falseHits, 2) << "</td><td>"
          << (l.coverage ? percent(*l.coverage, 1) : "–") << "</td><td>" << (l.fetches ? fixed(*l.fetches, 1) : "–") << "</td><td>" << (l.bytesPerRay ? fixed(*l.bytesPerRay, 0) : "–")
          << "</td><td>" << ms(l.reflectionMs) << "</td></tr>\n";
    h << "</table>\n";

    for (const SceneReport& sc : in.scenes) {
        h << "<h2 id=\"scene-" << htmlEscape(sc.name) << "\">" << htmlEscape(sc.name) << "</h2>\n<p class=\"note\">"
          << htmlEscape(sc.description) << " — " << sc.triangles << " triangles, " << sc.mirrorPixels
          << " mirror pixels; reference: Embree, " << ms(sc.referenceMs) << " ms (" << sc.referenceSource << ").</p>\n";
        // The strip: reference and every method's frame, and under each frame its error heatmap.
        h << "<div class=\"strip\"><table><tr><td>" << imgCell(sc.referenceImage, sc.name + ": reference")
          << "<div class=\"cap\"><b>reference</b><br><span class=\"acc\">Embree</span></div></td>";
        for (const std::string& m : in.methods) {
            const auto it = sc.images.find(m);
            const Row* row = nullptr;
            for (const Row& r : in.rows)
                if (r.scene == sc.name && r.method == m && in.key.holds(r)) row = &r;
            h << "<td>";
            if (it != sc.images.end() && row) {
                h << imgCell(it->second.first, sc.name + ": " + m) << "<div class=\"cap\"><b>" << htmlEscape(m)
                  << "</b><br><span class=\"acc\">" << percent(row->hitAccuracy, 1) << " hits"
                  << (row->probeSize ? ", " + probeLabel(row->probeSize) : "") << "</span></div>";
            } else {
                // The reason's first clause in the box, all of it on hover and under "Not run".
                std::string why = "not run";
                for (const Skip& k : in.skipped)
                    if (k.scene == sc.name && k.method == m) why = k.reason;
                const std::string brief = why.substr(0, why.find(':'));
                h << "<div class=\"na\" title=\"" << htmlEscape(why) << "\"><div><b>" << htmlEscape(m)
                  << "</b><br>not run:<br>" << htmlEscape(brief) << "</div></div>";
            }
            h << "</td>";
        }
        h << "</tr><tr><td class=\"note\" style=\"text-align:left\">error heatmaps →<br>relative hit error, log scale</td>";
        for (const std::string& m : in.methods) {
            const auto it = sc.images.find(m);
            h << "<td>";
            if (it != sc.images.end())
                h << imgCell(it->second.second, sc.name + ": " + m + " hit error")
                  << "<div class=\"cap acc\">" << htmlEscape(m) << " error</div>";
            h << "</td>";
        }
        h << "</tr></table></div>\n";
        h << "<p class=\"legend note\">Heatmap: <span style=\"background:#000\"></span>0.001 % "
             "<span style=\"background:#f00\"></span>0.01 % <span style=\"background:#ff0\"></span>0.1 % "
             "<span style=\"background:#fff\"></span>≥ 1 % of the ray length (both hit) "
             "<span style=\"background:#141e5a\"></span>both sky <span style=\"background:#0ff\"></span>status or "
             "bounces disagree <span style=\"background:#f0f\"></span>unresolved <span style=\"background:#808080\"></span>"
             "no answer; other pixels dimmed.</p>\n";

        // The table: every row of the scene.
        h << "<div class=\"tablewrap\"><table class=\"data\"><tr><th class=\"l\" rowspan=\"2\">method</th>"
             "<th rowspan=\"2\">probe</th><th rowspan=\"2\">layers</th><th rowspan=\"2\">budget</th>"
             "<th rowspan=\"2\">probes</th><th colspan=\"6\">share of mirror rays</th><th colspan=\"3\">colour</th>"
             "<th rowspan=\"2\">fetches / ray<br>mean / med / p99</th><th rowspan=\"2\">bytes / ray<br>mean</th><th colspan=\""
          << passes.size() << "\">time per frame: median ms (± half the range)</th></tr>\n<tr><th>hit acc.</th>"
             "<th>strict</th><th>false hits</th><th>missed</th><th>unresolved</th><th>coverage</th><th>MAE</th><th>PSNR dB</th><th>SSIM</th>";
        for (const std::string& p : passes) h << "<th>" << htmlEscape(p) << "</th>";
        h << "</tr>\n";
        bool blind = false;
        for (const std::string& m : in.methods)
            for (const Row& r : in.rows) {
                if (r.scene != sc.name || r.method != m) continue;
                const bool sum = in.key.holds(r);
                blind |= r.probeSize > 0 && !r.tracesLayers;
                h << "<tr" << (sum ? " class=\"sum\"" : "") << "><td class=\"l\"><code>" << htmlEscape(m) << "</code></td><td>"
                  << probeLabel(r.probeSize) << "</td><td>" << layersCell(r) << "</td><td>" << budgetLabel(r.probeBudget)
                  << "</td><td title=\"" << htmlEscape(r.probeSource.empty() ? "no probes" : "probes from: " + r.probeSource)
                  << "\">" << (r.probeSize ? std::to_string(r.probes.size()) : "–") << "</td><td>" << percent(r.hitAccuracy, 2) << "</td><td>"
                  << percent(r.hitAccuracyStrict, 2) << "</td><td>" << percent(r.falseHits, 2) << "</td><td>"
                  << percent(r.missedHits, 2) << "</td><td>" << percent(r.unresolved, 2) << "</td><td>" << (r.coverage ? percent(*r.coverage, 1) : "–")
                  << "</td><td>" << fixed(r.mae, 2) << "</td><td>" << fixed(r.psnr, 1)
                  << "</td><td>" << fixed(r.ssim, 3) << "</td><td>"
                  << (r.fetchesMean ? fixed(*r.fetchesMean, 1) + " / " + fixed(*r.fetchesMedian, 0) + " / " +
                                          fixed(*r.fetchesP99, 0)
                                    : "–")
                  << "</td><td>" << (r.bytesPerRay ? fixed(*r.bytesPerRay, 0) : "–") << "</td>";
                for (const std::string& name : passes) {
                    const auto it = std::find_if(r.passes.begin(), r.passes.end(), [&](const PassTime& t) { return t.name == name; });
                    if (it == r.passes.end()) {
                        h << "<td>–</td>";
                        continue;
                    }
                    h << "<td title=\"min " << ms(it->min) << ", max " << ms(it->max) << " over " << it->samples.size()
                      << " frames\">" << ms(it->median);
                    if (it->samples.size() > 1 && it->median > 0)
                        h << " <span class=\"spread\">±" << fixed(50.0 * (it->max - it->min) / it->median, 0) << "%</span>";
                    h << "</td>";
                }
                h << "</tr>\n";
            }
        h << "</table></div>\n<p class=\"note\">Shaded rows: " << htmlEscape(in.key.text())
          << ", and methods without probes, as in the strip, the summary and the accuracy plot. Budget: the automatic "
             "placement's (– where the probes came from the scene or --probes); probes: how many were used."
          << (blind ? " * the method reads one probe layer whatever --layers says: run once per probe size and budget." : "")
          << "</p>\n";

        std::vector<std::string> noFetches;
        const std::string fetches = fetchPlot(sc.name, in.rows, in.methods, in.options.probeSizes, in.key, noFetches);
        const std::string cost = costPlot(sc.name, in.rows, in.methods, in.key);
        h << "<div class=\"plots\">" << fetches << cost << "</div>\n";
        if (!noFetches.empty()) {
            std::string list;
            for (const std::string& m : noFetches) list += (list.empty() ? "" : ", ") + m;
            h << "<p class=\"note\">Not in the fetch plot (they count no fetches): " << htmlEscape(list) << ".";
            if (fetches.empty()) h << " No method here counts fetches.";
            h << "</p>\n";
        }
        // Coverage against layers: only where two or more layer counts ran.
        if (const std::string lm = layerPlotMethod(sc.name, in.rows, in.methods, in.key); !lm.empty()) {
            h << "<div class=\"plots layers\">" << coverageLayersPlot(sc.name, in.rows, lm, in.key)
              << fetchLayersPlot(sc.name, in.rows, lm, in.key) << "</div>\n";
            h << "<p class=\"note\">Coverage of <code>" << htmlEscape(lm) << "</code> at " << probeLabel(in.key.probeSize)
              << " against depth layers, one line per probe budget. Coverage is measured with <code>--unresolved "
              << htmlEscape(in.options.unresolved) << "</code>"
              << (in.options.unresolved == "flag" ? ": what the probes alone answer."
                                                  : "; with <code>--unresolved flag</code> it is what the probes alone answer.")
              << "</p>\n";
        }
    }

    if (!in.skipped.empty()) {
        h << "<h2>Not run</h2>\n<ul>\n";
        for (const Skip& k : in.skipped)
            h << "<li><code>" << htmlEscape(k.method) << "</code> on " << htmlEscape(k.scene) << ": " << htmlEscape(k.reason)
              << "</li>\n";
        h << "</ul>\n";
    }
    h << "<p class=\"note\">Spread (±) is half the range (max − min) of the timed frames, relative to their median. "
         "Strips and plots use "
      << htmlEscape(in.key.text()) << ". Full numbers: results.json, results.csv.</p>\n";
    // Click an image to see it at its own size (or larger), click again to shrink it.
    h << "<script>document.querySelectorAll('.strip img').forEach(function (i) { i.addEventListener('click', "
         "function () { i.classList.toggle('big'); }); });</script>\n";
    h << "</body></html>\n";
    return h.str();
}


}  // namespace cubetrace::cli::bench
