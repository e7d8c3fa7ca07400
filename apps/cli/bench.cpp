// `cubetrace bench`: runs every method on every scene on the same rays, times warm-up + N
// frames per pass, measures accuracy against the Embree reference (traced once per scene and
// size, cached under the output folder), and writes results.json / .csv / .md and a
// self-contained report.html. Output format: docs/bench.md.
#include "bench.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include <cubetrace/compare.h>
#include <cubetrace/error.h>
#include <cubetrace/headless_context.h>
#include <cubetrace/image_io.h>
#include <cubetrace/renderer.h>
#include <cubetrace/scene.h>

#include "args.h"
#include "real_scenes.h"
#include "tool_args.h"

namespace cubetrace::cli {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kMaxRepeat = 1000;
const int kSummaryProbeSize = RenderOptions{}.probeSize;  // the renderer's default (512)

// ---- small helpers ------------------------------------------------------------------------

std::vector<std::string> splitList(const std::string& text, const char* flag) {
    std::vector<std::string> out;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        const auto b = item.find_first_not_of(" \t"), e = item.find_last_not_of(" \t");
        CT_CHECK_AS(ErrorKind::Usage, b != std::string::npos) << flag << " '" << text << "': empty item in the list";
        out.push_back(item.substr(b, e - b + 1));
    }
    CT_CHECK_AS(ErrorKind::Usage, !out.empty()) << flag << ": expected a comma-separated list";
    return out;
}

std::vector<int> parseIntList(const std::string& text, const char* flag, int lo, int hi) {
    std::vector<int> out;
    for (const std::string& item : splitList(text, flag)) {
        std::size_t used = 0;
        int v = 0;
        try {
            v = std::stoi(item, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        CT_CHECK_AS(ErrorKind::Usage, used == item.size() && used > 0)
            << flag << " '" << text << "': '" << item << "' is not a whole number";
        CT_CHECK_AS(ErrorKind::Usage, v >= lo && v <= hi) << flag << " '" << text << "': " << v << " must be " << lo << ".." << hi;
        CT_CHECK_AS(ErrorKind::Usage, std::find(out.begin(), out.end(), v) == out.end())
            << flag << " '" << text << "': " << v << " is listed twice";
        out.push_back(v);
    }
    return out;
}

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

std::string percent(double v, int digits = 1) { return std::isfinite(v) ? fixed(100.0 * v, digits) + " %" : fixed(v, 0); }

std::string clockTime(double seconds) {
    const long s = std::lround(std::max(0.0, seconds));
    char buf[32];
    if (s >= 3600)
        std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
    else
        std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
    return buf;
}

std::string utcNow() {
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

std::string cpuModel() {
    std::ifstream in("/proc/cpuinfo");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("model name", 0) == 0) {
            const auto colon = line.find(':');
            if (colon != std::string::npos) return line.substr(line.find_first_not_of(" \t", colon + 1));
        }
    return "unknown CPU";
}

std::string probeLabel(int size) { return size > 0 ? std::to_string(size) + "²" : "–"; }

// ---- reference cache -------------------------------------------------------------------------

// FNV-1a, 64 bits: a content key for the cache, not a defence against anyone. compareFrame
// checks the cached rays bit for bit anyway, so a collision costs a re-trace, not a wrong figure.
class Hasher {
public:
    void bytes(const void* data, std::size_t size) {
        const auto* p = static_cast<const std::uint8_t*>(data);
        for (std::size_t i = 0; i < size; ++i) h_ = (h_ ^ p[i]) * 0x100000001b3ull;
    }
    template <typename T>
    void value(const T& v) {
        bytes(&v, sizeof v);
    }
    template <typename T>
    void vector(const std::vector<T>& v) {
        value(v.size());
        if (!v.empty()) bytes(v.data(), v.size() * sizeof(T));
    }
    void string(std::string_view s) {
        value(s.size());
        bytes(s.data(), s.size());
    }
    std::uint64_t digest() const { return h_; }

private:
    std::uint64_t h_ = 0xcbf29ce484222325ull;
};

// Everything the reference of a frame depends on: geometry, materials, textures, lighting,
// camera, image size and bounce budget (probes and methods do not change the rays).
std::uint64_t referenceKey(const Scene& s, int width, int height, int bounces) {
    Hasher h;
    h.string(CUBETRACE_VERSION);
    h.string(s.name);
    for (const Mesh& m : s.meshes) {
        h.string(m.name);
        h.vector(m.positions);
        h.vector(m.normals);
        h.vector(m.uvs);
        h.vector(m.indices);
        h.value(m.material);
        h.value(m.worldFromObject);
    }
    for (const Material& m : s.materials) {
        h.string(m.name);
        h.value(m.baseColor);
        h.value(m.texture);
        h.value(m.mirror);
        h.value(m.reflectance);
    }
    for (const Texture& t : s.textures) {
        h.value(t.width);
        h.value(t.height);
        h.vector(t.rgba);
    }
    h.value(s.light.direction);
    h.value(s.light.color);
    h.value(s.ambient);
    h.value(s.camera.position);
    h.value(s.camera.target);
    h.value(s.camera.up);
    h.value(s.camera.fovYDegrees);
    h.value(width);
    h.value(height);
    h.value(bounces);
    return h.digest();
}

constexpr char kCacheMagic[8] = {'C', 'T', 'B', 'E', 'N', 'C', 'H', '1'};

fs::path cachePath(const fs::path& dir, const Scene& s, int width, int height, int bounces) {
    std::string name;
    for (char c : s.name) name += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ? c : '_';
    return dir / "cache" / (name + "-" + std::to_string(width) + "x" + std::to_string(height) + "-b" + std::to_string(bounces) + ".bin");
}

std::optional<ReferenceFrame> loadCachedReference(const fs::path& path, std::uint64_t key) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return std::nullopt;
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (bytes.size() < sizeof kCacheMagic + sizeof key || std::memcmp(bytes.data(), kCacheMagic, sizeof kCacheMagic) != 0)
        return std::nullopt;
    std::uint64_t stored = 0;
    std::memcpy(&stored, bytes.data() + sizeof kCacheMagic, sizeof stored);
    if (stored != key) return std::nullopt;
    return ReferenceFrame::deserialize(std::string_view(bytes).substr(sizeof kCacheMagic + sizeof key));
}

void storeCachedReference(const fs::path& path, std::uint64_t key, const ReferenceFrame& reference) {
    std::string bytes(kCacheMagic, sizeof kCacheMagic);
    bytes.append(reinterpret_cast<const char*>(&key), sizeof key);
    bytes += reference.serialize();
    writeFileAtomic(path, bytes);
}

// ---- progress on stderr ------------------------------------------------------------------------

// A bar redrawn in place on a terminal; plain lines, one per finished run, anywhere else (CI
// logs). Frames are the unit of work: the estimate of what is left assumes they cost alike.
class Progress {
public:
    explicit Progress(std::size_t totalFrames) : total_(totalFrames), tty_(isatty(fileno(stderr))), start_(Clock::now()) {}

    void dropFrames(std::size_t n) { total_ -= std::min(total_, n); }
    void frameDone() { ++done_; }
    double elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
    std::string timeText() const {
        std::string s = clockTime(elapsed()) + " elapsed";
        if (done_ > 0 && total_ > done_) s += ", ~" + clockTime(elapsed() / double(done_) * double(total_ - done_)) + " left";
        return s;
    }

    /// What is running now (redraws the bar on a terminal, prints nothing otherwise).
    void status(const std::string& what) {
        if (!tty_) return;
        const int width = terminalWidth();
        const int barWidth = 24;
        const double f = total_ > 0 ? double(done_) / double(total_) : 1.0;
        const int filled = int(std::lround(f * barWidth));
        std::string bar = "[";
        for (int i = 0; i < barWidth; ++i) bar += i < filled ? "#" : "-";
        bar += "] ";
        char pct[16];
        std::snprintf(pct, sizeof pct, "%3d%% ", int(std::lround(100.0 * f)));
        std::string text = bar + pct + what + "  " + timeText();
        if (int(text.size()) > width - 1) text.resize(std::size_t(std::max(0, width - 1)));
        std::fprintf(stderr, "\r\x1b[K%s", text.c_str());
        std::fflush(stderr);
        drawn_ = true;
    }

    /// A line that stays (a finished run, a warning).
    void line(const std::string& text) {
        if (drawn_) std::fprintf(stderr, "\r\x1b[K");
        drawn_ = false;
        std::fprintf(stderr, "%s\n", text.c_str());
        std::fflush(stderr);
    }

    void finish() {
        if (drawn_) std::fprintf(stderr, "\r\x1b[K");
        drawn_ = false;
    }
    bool tty() const { return tty_; }
    std::size_t done() const { return done_; }
    std::size_t total() const { return total_; }

private:
    static int terminalWidth() {
        winsize w{};
        return ioctl(fileno(stderr), TIOCGWINSZ, &w) == 0 && w.ws_col > 20 ? int(w.ws_col) : 100;
    }
    std::size_t total_, done_ = 0;
    bool tty_;
    bool drawn_ = false;
    Clock::time_point start_;
};

// ---- one run ------------------------------------------------------------------------------

struct PassTime {
    std::string name;
    double median = 0.0, min = 0.0, max = 0.0;
    std::vector<double> samples;
};

struct Row {
    std::string scene, method;
    int probeSize = 0;  ///< 0: the method uses no probes
    int width = 0, height = 0, bounces = 0;
    std::vector<glm::vec3> probes;
    std::size_t mirrorPixels = 0, triangles = 0;
    Json metrics;  ///< the compared frame's metrics.json, as `compare` writes it (metricsJson)
    std::string timing, glRenderer;
    double hitAccuracy = 0, hitAccuracyStrict = 0, falseHits = 0, unresolved = 0, mae = 0, psnr = 0, ssim = 0;
    double referenceMs = 0;
    bool referenceReused = false;
    std::optional<double> fetchesMean, fetchesMedian, fetchesP99;
    /// Share of the rays the probes answered alone (neither unresolved nor left to the exact
    /// fallback); unset for methods without probes.
    std::optional<double> coverage;
    int repeats = 0;
    double setupMs = 0;
    std::vector<PassTime> passes;  ///< in the order the renderer ran them, then "total"
    double passMedian(std::string_view name) const {
        for (const PassTime& p : passes)
            if (p.name == name) return p.median;
        return std::nan("");
    }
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
    /// Per method: the frame and error heatmap at the summary probe size (data: URLs).
    std::map<std::string, std::pair<std::string, std::string>> images;
};

Row makeRow(const Scene& scene, const CompareResult& r, const std::vector<FrameStats>& timed, int bounces, double setupMs) {
    Row row;
    row.scene = scene.name;
    row.method = r.stats.method;
    row.probeSize = r.stats.probeSize;
    row.width = r.stats.width;
    row.height = r.stats.height;
    row.bounces = bounces;
    row.probes = r.stats.probes;
    row.mirrorPixels = r.mirrorPixels;
    row.metrics = metricsJson(scene, r, bounces);
    row.triangles = scene.triangleCount();
    row.timing = r.stats.timing;
    row.glRenderer = r.stats.glRenderer;
    row.hitAccuracy = r.hitAccuracy;
    row.hitAccuracyStrict = r.hitAccuracyStrict;
    row.falseHits = r.falseHits;
    row.unresolved = r.unresolved;
    row.mae = r.mae;
    row.psnr = r.psnrDb;
    row.ssim = r.ssim;
    row.referenceMs = r.referenceMs;
    row.referenceReused = r.referenceReused;
    row.fetchesMean = r.fetchesMean;
    row.fetchesMedian = r.fetchesMedian;
    row.fetchesP99 = r.fetchesP99;
    // Methods that trace the probes count their fetches; envmap and parallax never say unknown.
    if (r.fetchesMean) row.coverage = r.stats.rays.share(r.stats.rays.probeAnswered());
    row.repeats = int(timed.size());
    row.setupMs = setupMs;
    std::vector<double> totals(timed.size(), 0.0);
    for (std::size_t f = 0; f < timed.size(); ++f) {
        for (const auto& [name, t] : timed[f].timeMs) {
            auto it = std::find_if(row.passes.begin(), row.passes.end(), [&](const PassTime& p) { return p.name == name; });
            if (it == row.passes.end()) {
                row.passes.push_back({name, 0, 0, 0, {}});
                it = row.passes.end() - 1;
            }
            it->samples.push_back(t);
            totals[f] += t;
        }
    }
    row.passes.push_back({"total", 0, 0, 0, totals});
    for (PassTime& p : row.passes) {
        p.median = median(p.samples);
        p.min = p.samples.empty() ? std::nan("") : *std::min_element(p.samples.begin(), p.samples.end());
        p.max = p.samples.empty() ? std::nan("") : *std::max_element(p.samples.begin(), p.samples.end());
    }
    return row;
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
    j["coverage"] = optionalNumber(r.coverage);
    j["time_ms"] = median;  // over the timed frames, not the compared frame's own
    j["repeats"] = r.repeats;
    j["time_ms_min"] = lo;
    j["time_ms_max"] = hi;
    j["time_ms_samples"] = samples;
    j["setup_ms"] = r.setupMs;
    j["reference_reused"] = r.referenceReused;
    return j;
}

// The probe size whose rows stand for a method in the summary, the strips and the
// accuracy/cost plot: the renderer's default if it was run, else the nearest (larger on a tie).
int summaryProbeSize(const std::vector<int>& sizes) {
    int best = sizes.front();
    for (int s : sizes) {
        const int d = std::abs(s - kSummaryProbeSize), bd = std::abs(best - kSummaryProbeSize);
        if (d < bd || (d == bd && s > best)) best = s;
    }
    return best;
}

// ---- summary ---------------------------------------------------------------------------------

struct SummaryLine {
    std::string method;
    int scenes = 0;
    double hitAccuracy = 0, falseHits = 0, reflectionMs = 0;
    std::optional<double> fetches, coverage;
};

// Per method over the scenes it ran on, at the summary probe size: medians across scenes.
std::vector<SummaryLine> summarize(const std::vector<Row>& rows, const std::vector<std::string>& methods, int probeSize) {
    std::vector<SummaryLine> out;
    for (const std::string& m : methods) {
        std::vector<double> acc, fh, refl, fetch, cover;
        for (const Row& r : rows) {
            if (r.method != m || (r.probeSize != 0 && r.probeSize != probeSize)) continue;
            acc.push_back(r.hitAccuracy);
            fh.push_back(r.falseHits);
            refl.push_back(r.passMedian("reflection"));
            if (r.fetchesMean) fetch.push_back(*r.fetchesMean);
            if (r.coverage) cover.push_back(*r.coverage);
        }
        if (acc.empty()) continue;
        SummaryLine s{m, int(acc.size()), median(acc), median(fh), median(refl), std::nullopt, std::nullopt};
        if (!fetch.empty()) s.fetches = median(fetch);
        if (!cover.empty()) s.coverage = median(cover);
        out.push_back(s);
    }
    return out;
}

std::string summaryText(const std::vector<SummaryLine>& lines, int probeSize) {
    std::string s;
    char buf[256];
    std::snprintf(buf, sizeof buf, "%-18s %6s %12s %11s %10s %12s %14s\n", "method", "scenes", "hit acc.", "false hits",
                  "coverage", "fetches/ray", "reflection ms");
    s += buf;
    for (const SummaryLine& l : lines) {
        std::snprintf(buf, sizeof buf, "%-18s %6d %12s %11s %10s %12s %14s\n", l.method.c_str(), l.scenes,
                      percent(l.hitAccuracy, 2).c_str(), percent(l.falseHits, 2).c_str(),
                      l.coverage ? percent(*l.coverage, 1).c_str() : "–", l.fetches ? fixed(*l.fetches, 1).c_str() : "–",
                      ms(l.reflectionMs).c_str());
        s += buf;
    }
    s += "(medians over the scenes each method ran on; probe size " + probeLabel(probeSize) +
         " for methods with probes; coverage: rays the probes answered alone)\n";
    return s;
}

// ---- results.csv / results.md ----------------------------------------------------------------

std::vector<std::string> passNames(const std::vector<Row>& rows) {
    std::vector<std::string> names;
    for (const Row& r : rows)
        for (const PassTime& p : r.passes)
            if (p.name != "total" && std::find(names.begin(), names.end(), p.name) == names.end()) names.push_back(p.name);
    names.push_back("total");
    return names;
}

std::string numberCell(const Json& v) { return v.is_null() ? std::string() : v.is_string() ? v.get<std::string>() : v.dump(); }

std::string resultsCsv(const std::vector<Row>& rows) {
    const std::vector<std::string> passes = passNames(rows);
    static const char* kScalar[] = {"scene", "method", "width", "height", "probe_size", "probes", "probes_baked", "layers",
                                    "probe_bytes", "mirror_pixels", "triangles", "timing", "gl_renderer", "version",
                                    "bounces", "hit_accuracy", "hit_accuracy_strict", "false_hits", "unresolved", "mae",
                                    "psnr_db", "ssim", "reference_ms", "reference_rays_per_second", "fetches_mean",
                                    "fetches_median", "fetches_p99", "coverage", "repeats", "setup_ms", "reference_reused"};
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

std::string resultsMarkdown(const std::vector<Row>& rows, const std::vector<SceneReport>& scenes,
                            const std::vector<SummaryLine>& summary, int summaryProbe, const std::vector<Skip>& skipped) {
    std::string s = "| method | scenes | median hit accuracy | false hits | coverage | fetches / ray | reflection ms |\n"
                    "|---|---:|---:|---:|---:|---:|---:|\n";
    for (const SummaryLine& l : summary)
        s += "| `" + l.method + "` | " + std::to_string(l.scenes) + " | " + percent(l.hitAccuracy, 2) + " | " +
             percent(l.falseHits, 2) + " | " + (l.coverage ? percent(*l.coverage, 1) : "–") + " | " +
             (l.fetches ? fixed(*l.fetches, 1) : "–") + " | " + ms(l.reflectionMs) + " |\n";
    s += "\nMedians over the scenes each method ran on, at probe size " + probeLabel(summaryProbe) +
         " (methods without probes have one row per scene). Coverage: share of the rays the probes answered alone.\n";
    // Then one table per scene: every row, times as medians of the timed frames.
    const std::vector<std::string> passes = passNames(rows);
    for (const SceneReport& sc : scenes) {
        s += "\n### " + sc.name + "\n\n" + sc.description + "; " + std::to_string(sc.triangles) + " triangles, " +
             std::to_string(sc.mirrorPixels) + " mirror pixels.\n\n";
        s += "| method | probe | hit acc. | strict | false hits | unresolved | coverage | MAE | PSNR dB | fetches mean / p99 |";
        for (const std::string& p : passes) s += " " + p + " ms |";
        s += "\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|";
        for (std::size_t i = 0; i < passes.size(); ++i) s += "---:|";
        s += "\n";
        for (const Row& r : rows) {
            if (r.scene != sc.name) continue;
            s += "| `" + r.method + "` | " + probeLabel(r.probeSize) + " | " + percent(r.hitAccuracy, 2) + " | " +
                 percent(r.hitAccuracyStrict, 2) + " | " + percent(r.falseHits, 2) + " | " + percent(r.unresolved, 2) + " | " +
                 (r.coverage ? percent(*r.coverage, 1) : "–") + " | " + fixed(r.mae, 2) + " | " + fixed(r.psnr, 1) + " | " +
                 (r.fetchesMean ? fixed(*r.fetchesMean, 1) + " / " + fixed(*r.fetchesP99, 0) : "–") + " |";
            // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on `" " + std::string` here.
            for (const std::string& p : passes) {
                s += ' ';
                s += ms(r.passMedian(p));
                s += " |";
            }
            s += "\n";
        }
        for (const Skip& k : skipped)
            if (k.scene == sc.name) s += "\nNot run: `" + k.method + "` — " + k.reason + "\n";
    }
    return s;
}

// ---- SVG plots -------------------------------------------------------------------------------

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
};

struct Plot {
    std::string title;
    Axis x, y;
    std::vector<Series> series;
    bool labelPoints = false;  ///< write the series name beside each point (scatter plots)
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
    constexpr double kW = 560, kH = 330, kLeft = 64, kRight = 150, kTop = 34, kBottom = 52;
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
        const std::string color = methodColor(se.name);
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

std::string fetchPlot(const std::string& scene, const std::vector<Row>& rows, const std::vector<std::string>& methods,
                      const std::vector<int>& probeSizes, std::vector<std::string>& noFetches) {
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
                     int summaryProbe) {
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
            if (r.scene != scene || r.method != m || (r.probeSize != 0 && r.probeSize != summaryProbe)) continue;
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

// ---- report.html -------------------------------------------------------------------------------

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
.plots { display: flex; flex-wrap: wrap; gap: 16px; } .plots svg { border: 1px solid #ddd; }
code { background: #f3f3f3; padding: 0 3px; border-radius: 3px; }
)";

std::string imgCell(const std::string& url, const std::string& alt) {
    return "<img src=\"" + url + "\" alt=\"" + htmlEscape(alt) + "\" title=\"" + htmlEscape(alt) + " (click to zoom)\">";
}

struct ReportInputs {
    const BenchOptions& options;
    const std::vector<std::string>& methods;
    const std::vector<Row>& rows;
    const std::vector<SceneReport>& scenes;
    const std::vector<Skip>& skipped;
    const std::vector<SummaryLine>& summary;
    int summaryProbe;
    std::string glRenderer, timing, started, cpu;
    double wallSeconds;
};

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
    meta("frame", std::to_string(in.options.width) + "×" + std::to_string(in.options.height) + ", probes " + sizes +
                      ", bounces " + std::to_string(in.options.bounces));
    meta("command", in.options.commandLine);
    h << "</table>\n";

    h << "<h2>Summary</h2>\n<p class=\"note\">Per method, medians over the scenes it ran on, at probe size "
      << probeLabel(in.summaryProbe)
      << " for methods with probes. Hit accuracy: share of mirror rays whose final hit lies within 1 % of the ray "
         "length of the Embree reference hit (status agreeing). False hits: a hit reported where the reference hit "
         "something else or nothing. Coverage: share of the rays the probes answered alone (neither unresolved nor "
         "left to the exact fallback). Fetches: texture fetches per ray, counted by the tracing methods.</p>\n";
    h << "<table class=\"data\"><tr><th class=\"l\">method</th><th>scenes</th><th>hit accuracy</th><th>false hits</th>"
         "<th>coverage</th><th>fetches / ray</th><th>reflection ms</th></tr>\n";
    for (const SummaryLine& l : in.summary)
        h << "<tr><td class=\"l\"><code>" << htmlEscape(l.method) << "</code></td><td>" << l.scenes << "</td><td>"
          << percent(l.hitAccuracy, 2) << "</td><td>" << percent(l.falseHits, 2) << "</td><td>"
          << (l.coverage ? percent(*l.coverage, 1) : "–") << "</td><td>" << (l.fetches ? fixed(*l.fetches, 1) : "–") << "</td><td>" << ms(l.reflectionMs) << "</td></tr>\n";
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
                if (r.scene == sc.name && r.method == m && (r.probeSize == 0 || r.probeSize == in.summaryProbe)) row = &r;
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
             "<th rowspan=\"2\">probe</th><th colspan=\"5\">share of mirror rays</th><th colspan=\"3\">colour</th>"
             "<th rowspan=\"2\">fetches / ray<br>mean / med / p99</th><th colspan=\""
          << passes.size() << "\">time per frame: median ms (± half the range)</th></tr>\n<tr><th>hit acc.</th>"
             "<th>strict</th><th>false hits</th><th>unresolved</th><th>coverage</th><th>MAE</th><th>PSNR dB</th><th>SSIM</th>";
        for (const std::string& p : passes) h << "<th>" << htmlEscape(p) << "</th>";
        h << "</tr>\n";
        for (const std::string& m : in.methods)
            for (const Row& r : in.rows) {
                if (r.scene != sc.name || r.method != m) continue;
                const bool sum = r.probeSize == 0 || r.probeSize == in.summaryProbe;
                h << "<tr" << (sum ? " class=\"sum\"" : "") << "><td class=\"l\"><code>" << htmlEscape(m) << "</code></td><td>"
                  << probeLabel(r.probeSize) << "</td><td>" << percent(r.hitAccuracy, 2) << "</td><td>"
                  << percent(r.hitAccuracyStrict, 2) << "</td><td>" << percent(r.falseHits, 2) << "</td><td>"
                  << percent(r.unresolved, 2) << "</td><td>" << (r.coverage ? percent(*r.coverage, 1) : "–")
                  << "</td><td>" << fixed(r.mae, 2) << "</td><td>" << fixed(r.psnr, 1)
                  << "</td><td>" << fixed(r.ssim, 3) << "</td><td>"
                  << (r.fetchesMean ? fixed(*r.fetchesMean, 1) + " / " + fixed(*r.fetchesMedian, 0) + " / " +
                                          fixed(*r.fetchesP99, 0)
                                    : "–")
                  << "</td>";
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
        h << "</table></div>\n<p class=\"note\">Shaded rows: probe size " << probeLabel(in.summaryProbe)
          << " and methods without probes, as in the strip, the summary and the accuracy plot.</p>\n";

        std::vector<std::string> noFetches;
        const std::string fetches = fetchPlot(sc.name, in.rows, in.methods, in.options.probeSizes, noFetches);
        const std::string cost = costPlot(sc.name, in.rows, in.methods, in.summaryProbe);
        h << "<div class=\"plots\">" << fetches << cost << "</div>\n";
        if (!noFetches.empty()) {
            std::string list;
            for (const std::string& m : noFetches) list += (list.empty() ? "" : ", ") + m;
            h << "<p class=\"note\">Not in the fetch plot (they count no fetches): " << htmlEscape(list) << ".";
            if (fetches.empty()) h << " No method here counts fetches.";
            h << "</p>\n";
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
         "Strips and plots use probe size "
      << probeLabel(in.summaryProbe) << ". Full numbers: results.json, results.csv.</p>\n";
    // Click an image to see it at its own size (or larger), click again to shrink it.
    h << "<script>document.querySelectorAll('.strip img').forEach(function (i) { i.addEventListener('click', "
         "function () { i.classList.toggle('big'); }); });</script>\n";
    h << "</body></html>\n";
    return h.str();
}

std::string describeScene(const std::string& arg) {
    if (const RealScene* real = findRealScene(arg)) return describeRealScene(*real);
    for (const BuiltinSceneInfo& s : builtinScenes())
        if (s.name == arg) return std::string(s.description);
    return "scene file " + arg;
}

}  // namespace

BenchOptions quickBenchOptions(BenchOptions o) {
    // Three scenes that differ (closed room, open sky, flat mirror), no `dense`; tiny frames.
    o.scenes = {"sphere-room", "torus", "planar"};
    o.width = o.height = 64;
    o.probeSizes = {32, 64};
    o.repeat = 1;
    return o;
}

int runBench(const BenchOptions& options) {
    const auto wallStart = Clock::now();
    const std::string started = utcNow();
    CT_CHECK_AS(ErrorKind::Usage, !options.out.empty()) << "bench: --out DIR is required";
    CT_CHECK_AS(ErrorKind::Usage, options.repeat >= 1 && options.repeat <= kMaxRepeat)
        << "--repeat " << options.repeat << ": must be 1.." << kMaxRepeat;
    CT_CHECK_AS(ErrorKind::Usage, !options.probeSizes.empty()) << "--probe-sizes: needs at least one size";

    // Methods: every registered one by default, so methods added later join the bench.
    std::vector<std::string> methods;
    if (options.methods.empty()) {
        for (const MethodInfo& m : reflectionMethods()) methods.emplace_back(m.name);
    } else {
        for (const std::string& m : options.methods) {
            const bool known = std::any_of(reflectionMethods().begin(), reflectionMethods().end(),
                                           [&](const MethodInfo& i) { return i.name == m; });
            if (!known) {
                std::string valid;
                for (const MethodInfo& i : reflectionMethods()) valid += (valid.empty() ? "" : ", ") + std::string(i.name);
                throw Error(ErrorKind::Usage, "--methods: unknown method '" + m + "' (valid: " + valid + ")");
            }
            CT_CHECK_AS(ErrorKind::Usage, std::find(methods.begin(), methods.end(), m) == methods.end())
                << "--methods: '" << m << "' is listed twice";
            methods.push_back(m);
        }
    }
    std::vector<std::string> sceneArgs = expandRealScenes(options.scenes);
    if (sceneArgs.empty())
        for (const BuiltinSceneInfo& s : builtinScenes()) sceneArgs.emplace_back(s.name);
    for (int size : options.probeSizes) {
        RenderOptions check;
        check.width = options.width;
        check.height = options.height;
        check.probeSize = size;
        check.bounces = options.bounces;
        check.method = methods.front();
        validateRenderOptions(check);  // the flags' ranges, before anything expensive
    }

    // Scenes first, so a bad name or file fails before any GL work.
    std::vector<Scene> scenes;
    for (const std::string& a : sceneArgs) {
        const RealScene* real = findRealScene(a);
        scenes.push_back(real ? loadRealScene(*real) : loadScene(a));
    }

    std::error_code ec;
    fs::create_directories(options.out / "cache", ec);
    for (const char* f : {"results.json", "results.csv", "results.md", "report.html", "summary.txt"}) checkWritable(options.out / f);

    HeadlessContext context;
    const std::size_t framesPerRun = std::size_t(options.repeat) + 1;
    Progress progress(scenes.size() * methods.size() * options.probeSizes.size() * framesPerRun);
    const int summaryProbe = summaryProbeSize(options.probeSizes);

    std::vector<Row> rows;
    std::vector<Skip> skipped;
    std::vector<SceneReport> reports;
    std::string glRendererName = glRenderer(), timing;

    for (std::size_t si = 0; si < scenes.size(); ++si) {
        const Scene& scene = scenes[si];
        SceneReport report;
        report.name = scene.name;
        report.description = describeScene(sceneArgs[si]);
        report.triangles = scene.triangleCount();

        const std::uint64_t key = referenceKey(scene, options.width, options.height, options.bounces);
        const fs::path cacheFile = cachePath(options.out, scene, options.width, options.height, options.bounces);
        std::optional<ReferenceFrame> reference = loadCachedReference(cacheFile, key);
        bool referenceFromDisk = reference.has_value();
        bool referenceStored = false;

        for (const std::string& method : methods) {
            for (std::size_t pi = 0; pi < options.probeSizes.size(); ++pi) {
                const int probeSize = options.probeSizes[pi];
                const std::string what = scene.name + " · " + method + " · " + probeLabel(probeSize);
                RenderOptions ro;
                ro.width = options.width;
                ro.height = options.height;
                ro.probeSize = probeSize;
                ro.method = method;
                ro.bounces = options.bounces;
                ro.shaderDir = options.shaderDir;
                progress.status(what + " · set-up");
                const auto setupStart = Clock::now();
                std::unique_ptr<Renderer> renderer;
                try {
                    renderer = std::make_unique<Renderer>(scene, ro);
                } catch (const Error& e) {
                    // A method that refuses a scene (planar on a curved mirror) is noted, not fatal.
                    if (e.kind() != ErrorKind::Usage && e.kind() != ErrorKind::Input) throw;
                    skipped.push_back({scene.name, method, e.what()});
                    progress.dropFrames((options.probeSizes.size() - pi) * framesPerRun);
                    progress.line("bench: " + scene.name + " · " + method + ": not run: " + e.what());
                    break;
                }
                const double setupMs = std::chrono::duration<double, std::milli>(Clock::now() - setupStart).count();

                // Frame 0 warms up (lazy shader compilation, first-touch of memory) and is the
                // frame whose rays are measured; the repeats are timed.
                progress.status(what + " · warm-up");
                FrameStats stats;
                FrameCapture capture;
                Image image = renderer->render(&stats, &capture);
                progress.frameDone();
                const CompareResult result = compareFrame(
                    scene, std::move(image), stats, capture,
                    {.bounces = options.bounces,
                     .progress = [&](std::size_t done, std::size_t total) {
                         progress.status(scene.name + " · reference (Embree) " + std::to_string(done) + " / " +
                                         std::to_string(total) + " rays");
                     },
                     .reference = reference ? &*reference : nullptr});
                if (!result.referenceReused) {
                    // Traced now (first use, or the cached one did not match these rays).
                    reference = result.referenceFrame;
                    referenceFromDisk = false;
                    referenceStored = false;
                }
                if (!referenceStored && !referenceFromDisk) {
                    storeCachedReference(cacheFile, key, *reference);
                    referenceStored = true;
                }
                std::vector<FrameStats> timed;
                for (int k = 0; k < options.repeat; ++k) {
                    progress.status(what + " · repeat " + std::to_string(k + 1) + "/" + std::to_string(options.repeat));
                    FrameStats s;
                    renderer->render(&s);
                    timed.push_back(std::move(s));
                    progress.frameDone();
                }
                renderer.reset();
                if (timing.empty()) timing = stats.timing;
                glRendererName = stats.glRenderer;

                Row row = makeRow(scene, result, timed, options.bounces, setupMs);
                report.mirrorPixels = result.mirrorPixels;
                report.referenceMs = result.referenceMs;
                report.referenceSource = referenceFromDisk ? "cached in " + cacheFile.filename().string() : "traced";
                if (report.referenceImage.empty()) report.referenceImage = pngDataUrl(result.reference);
                const bool usesProbes = stats.probeSize > 0;
                if (!usesProbes || probeSize == summaryProbe)
                    report.images[method] = {pngDataUrl(result.image), pngDataUrl(result.error)};
                progress.line("bench: [" + std::to_string(progress.done()) + "/" + std::to_string(progress.total()) + "] " +
                              scene.name + " · " + method + (usesProbes ? " · " + probeLabel(probeSize) : "") +
                              ": hit accuracy " + percent(row.hitAccuracy, 2) + ", reflection " +
                              ms(row.passMedian("reflection")) + " ms, total " + ms(row.passMedian("total")) + " ms  (" +
                              progress.timeText() + ")");
                rows.push_back(std::move(row));
                // A method without probes gives the same frame at every probe size: run it once.
                if (!usesProbes) {
                    progress.dropFrames((options.probeSizes.size() - pi - 1) * framesPerRun);
                    break;
                }
            }
        }
        reports.push_back(std::move(report));
    }
    progress.finish();

    const std::vector<SummaryLine> summary = summarize(rows, methods, summaryProbe);
    const double wallSeconds = std::chrono::duration<double>(Clock::now() - wallStart).count();
    const std::string cpu = cpuModel();

    Json j;
    j["version"] = CUBETRACE_VERSION;
    j["started"] = started;
    j["wall_s"] = wallSeconds;
    j["command"] = options.commandLine;
    j["gl_renderer"] = glRendererName;
    j["timing"] = timing;
    j["cpu"] = cpu;
    j["cpu_threads"] = std::thread::hardware_concurrency();
    j["options"] = {{"scenes", sceneArgs},
                    {"methods", methods},
                    {"width", options.width},
                    {"height", options.height},
                    {"probe_sizes", options.probeSizes},
                    {"repeat", options.repeat},
                    {"bounces", options.bounces},
                    {"summary_probe_size", summaryProbe}};
    j["scenes"] = Json::array();
    for (const SceneReport& r : reports)
        j["scenes"].push_back({{"scene", r.name},
                               {"description", r.description},
                               {"triangles", r.triangles},
                               {"mirror_pixels", r.mirrorPixels},
                               {"reference_ms", r.referenceMs},
                               {"reference_source", r.referenceSource}});
    j["rows"] = Json::array();
    for (const Row& r : rows) j["rows"].push_back(rowJson(r));
    j["skipped"] = Json::array();
    for (const Skip& k : skipped) j["skipped"].push_back({{"scene", k.scene}, {"method", k.method}, {"reason", k.reason}});
    j["summary"] = Json::array();
    for (const SummaryLine& l : summary)
        j["summary"].push_back({{"method", l.method},
                                {"scenes", l.scenes},
                                {"hit_accuracy", l.hitAccuracy},
                                {"false_hits", l.falseHits},
                                {"fetches_mean", optionalNumber(l.fetches)},
                                {"coverage", optionalNumber(l.coverage)},
                                {"reflection_ms", numberOrNull(l.reflectionMs)}});

    const std::string text = summaryText(summary, summaryProbe);
    writeFileAtomic(options.out / "results.json", j.dump(2) + "\n");
    writeFileAtomic(options.out / "results.csv", resultsCsv(rows));
    writeFileAtomic(options.out / "results.md", resultsMarkdown(rows, reports, summary, summaryProbe, skipped));
    writeFileAtomic(options.out / "summary.txt", text);
    writeFileAtomic(options.out / "report.html",
                    reportHtml({options, methods, rows, reports, skipped, summary, summaryProbe, glRendererName, timing,
                                started, cpu, wallSeconds}));

    std::printf("cubetrace bench — %zu scene(s), %zu method(s), %dx%d, %s; %s\n", scenes.size(), methods.size(),
                options.width, options.height, glRendererName.c_str(), clockTime(wallSeconds).c_str());
    std::printf("%s", text.c_str());
    std::printf("wrote %s/{results.json,results.csv,results.md,summary.txt,report.html}\n", options.out.string().c_str());
    return 0;
}

BenchCommand::BenchCommand(CLI::App& app)
    : command_(app.add_subcommand("bench", "every method on every scene: accuracy against the reference and cost; "
                                           "results.json/.csv and report.html")) {
    command_->add_option("--scenes", scenes_,
                         "comma-separated built-in scenes, files, `real` (models from Debian packages: "
                         "scripts/install-models.sh) or real:NAME (default: every built-in scene)");
    command_->add_option("--methods", methods_, "comma-separated methods (default: all, see `cubetrace methods`)");
    command_->add_option("--size", size_, "frame size WIDTHxHEIGHT")->capture_default_str();
    command_->add_option("--probe-sizes", probeSizes_, "comma-separated probe face resolutions")->capture_default_str();
    command_->add_option("--repeat", repeat_, "timed frames per run, after one warm-up frame")->capture_default_str();
    command_->add_option("--bounces", bounces_, "reflections a path may have, the first mirror's included")->capture_default_str();
    command_->add_flag("--quick", quick_,
                       "small and fast (CI): sphere-room,torus,planar at 64x64, probes 32,64, 1 repeat; "
                       "flags given explicitly still win");
    command_->add_option("--out", out_, "output folder (results, report, reference cache)")->required();
    command_->add_option("--shader-dir", shaderDir_, "read shaders from this folder first (development)");
}

int BenchCommand::run() const {
    BenchOptions o;
    if (quick_) o = quickBenchOptions(o);
    const auto given = [&](const char* flag) { return command_->count(flag) > 0; };
    if (given("--scenes")) o.scenes = splitList(scenes_, "--scenes");
    if (given("--methods")) o.methods = splitList(methods_, "--methods");
    if (given("--size") || !quick_) std::tie(o.width, o.height) = parseSize(size_, "--size", 8192);
    if (given("--probe-sizes") || !quick_) o.probeSizes = parseIntList(probeSizes_, "--probe-sizes", 1, 1 << 20);
    if (given("--repeat") || !quick_) o.repeat = repeat_;
    o.bounces = bounces_;
    o.out = out_;
    if (!shaderDir_.empty()) o.shaderDir = fs::path(shaderDir_);

    // The effective command, so a row of results can be reproduced exactly.
    std::string scenes, methods, probes;
    for (const std::string& s : o.scenes) scenes += (scenes.empty() ? "" : ",") + s;
    for (const std::string& m : o.methods) methods += (methods.empty() ? "" : ",") + m;
    for (int p : o.probeSizes) probes += (probes.empty() ? "" : ",") + std::to_string(p);
    o.commandLine = "cubetrace bench" + (scenes.empty() ? std::string() : " --scenes " + scenes) +
                    (methods.empty() ? std::string() : " --methods " + methods) + " --size " + std::to_string(o.width) +
                    "x" + std::to_string(o.height) + " --probe-sizes " + probes + " --repeat " + std::to_string(o.repeat) +
                    " --bounces " + std::to_string(o.bounces) + " --out " + o.out.string();
    return runBench(o);
}

}  // namespace cubetrace::cli
