// `cubetrace bench`: runs every method on every scene on the same rays (at every probe size,
// layer count and placement budget for methods with probes), times warm-up + N frames per
// pass, measures accuracy against the Embree reference (traced once per scene and size, cached
// under the output folder), and hands the rows to the writers (bench_report.h): results.json /
// .csv / .md and a self-contained report.html. Output format: docs/bench.md.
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
#include <tuple>

#include <nlohmann/json.hpp>

#include <cubetrace/compare.h>
#include <cubetrace/error.h>
#include <cubetrace/headless_context.h>
#include <cubetrace/image_io.h>
#include <cubetrace/renderer.h>
#include <cubetrace/scene.h>

#include "args.h"
#include "bench_report.h"
#include "progress.h"
#include "real_scenes.h"
#include "tool_args.h"

namespace cubetrace::cli {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kMaxRepeat = 1000;
using namespace bench;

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

// ---- one run ------------------------------------------------------------------------------

Row makeRow(const Scene& scene, const CompareResult& r, const std::vector<FrameStats>& timed, int bounces, double setupMs) {
    Row row;
    row.scene = scene.name;
    row.method = r.stats.method;
    row.probeSize = r.stats.probeSize;
    row.layers = r.stats.layers;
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
    row.missedHits = r.missedHits;
    row.unresolved = r.unresolved;
    row.mae = r.mae;
    row.psnr = r.psnrDb;
    row.ssim = r.ssim;
    row.referenceMs = r.referenceMs;
    row.referenceReused = r.referenceReused;
    row.fetchesMean = r.fetchesMean;
    row.fetchesMedian = r.fetchesMedian;
    row.fetchesP99 = r.fetchesP99;
    row.bytesPerRay = r.bytesPerRay;
    // Methods that trace the probes count their fetches; envmap and parallax never say unknown.
    if (r.fetchesMean) row.coverage = r.stats.rays.share(r.stats.rays.probeAnswered());
    row.unknownReasons = r.stats.rays.unknownReasons;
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

// The probe options of one run of a method: a point of the probe size × budget × layers sweep.
struct Combo {
    int probeSize = 0, layers = 0;
    std::optional<int> budget;  ///< unset: the placement uses none (--probes, the scene's own probes)
};

RenderOptions comboOptions(const BenchOptions& o, const std::string& method, const Combo& c) {
    RenderOptions ro;
    ro.width = o.width;
    ro.height = o.height;
    ro.probeSize = c.probeSize;
    ro.layers = c.layers;
    ro.probeBudget = c.budget.value_or(o.probeBudgets.front());
    ro.method = method;
    ro.bounces = o.bounces;
    ro.self = o.self;
    ro.unresolved = o.unresolved;
    ro.path = o.path;
    ro.placement = o.placement;
    ro.probes = o.probes;
    ro.shaderDir = o.shaderDir;
    return ro;
}

std::string comboLabel(const Combo& c) {
    return probeLabel(c.probeSize) + " · " + layersLabel(c.layers) + (c.budget ? " · budget " + std::to_string(*c.budget) : "");
}

// Where a scene's probes come from, as the renderer decides (RenderOptions::placement).
std::string probeSource(const BenchOptions& o, const Scene& scene) {
    if (!o.probes.empty()) return "probes";
    if (o.placement == "scene" && !scene.probes.empty()) return "scene";
    return o.placement == "view" ? "view" : "auto";
}

// Whether the automatic placement, and so the budget, decides a scene's probes.
bool budgetUsed(const BenchOptions& o, const Scene& scene) {
    const std::string source = probeSource(o, scene);
    return source == "auto" || source == "view";
}

// A method's runs on a scene, in the order rows are listed: probe size, then budget (only one
// where the placement uses none: they would give the same frame), then layers; a scene outside
// BenchOptions::sweepScenes runs the summary's layers and budget only. When it is not yet known
// whether the method traces layers, the most layers go first: a frame with fewer layers than
// asked for says the method reads one, and the other counts need not run.
std::vector<Combo> methodCombos(const BenchOptions& o, const Scene& scene, std::optional<bool> tracesLayers) {
    const bool sweep = o.sweepScenes.empty() ||
                       std::find(o.sweepScenes.begin(), o.sweepScenes.end(), scene.name) != o.sweepScenes.end();
    const SummaryKey key = summaryKey(o);
    std::vector<int> layers = sweep ? o.layers : std::vector<int>{key.layers};
    std::vector<int> budgets = sweep ? o.probeBudgets : std::vector<int>{key.probeBudget};
    if (!budgetUsed(o, scene)) budgets.resize(1);
    if (!tracesLayers && layers.size() > 1) {
        const auto most = std::max_element(layers.begin(), layers.end());
        std::rotate(layers.begin(), most, most + 1);
    }
    std::vector<Combo> out;
    for (int size : o.probeSizes)
        for (int b : budgets)
            for (int n : layers) out.push_back({size, n, budgetUsed(o, scene) ? std::optional<int>(b) : std::nullopt});
    return out;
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
    // One scene sweeps layers, so CI sees the sweep and the coverage plot for a few seconds more;
    // the summary stays at the default layers.
    o.layers = {1, kDefaultProbeLayers};
    o.sweepScenes = {"sphere-room"};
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
    CT_CHECK_AS(ErrorKind::Usage, !options.layers.empty()) << "--layers: needs at least one layer count";
    CT_CHECK_AS(ErrorKind::Usage, !options.probeBudgets.empty()) << "--probe-budgets: needs at least one budget";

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
    std::vector<std::string> sceneArgs;
    // Each scene once, in the order first given (`--scenes real,real:engine` names one twice).
    for (std::string& a : expandRealScenes(options.scenes))
        if (std::find(sceneArgs.begin(), sceneArgs.end(), a) == sceneArgs.end()) sceneArgs.push_back(std::move(a));
    if (sceneArgs.empty())
        for (const BuiltinSceneInfo& s : builtinScenes()) sceneArgs.emplace_back(s.name);
    // The flags' ranges and the probe memory of every combination, before anything expensive.
    for (int size : options.probeSizes)
        for (int n : options.layers)
            for (int b : options.probeBudgets) validateRenderOptions(comboOptions(options, methods.front(), {size, n, b}));

    // Scenes first, so a bad name or file fails before any GL work.
    std::vector<Scene> scenes;
    for (const std::string& a : sceneArgs) {
        const RealScene* real = findRealScene(a);
        scenes.push_back(real ? loadRealScene(*real) : loadScene(a));
    }
    for (const std::string& name : options.sweepScenes)
        CT_CHECK_AS(ErrorKind::Usage,
                    std::any_of(scenes.begin(), scenes.end(), [&](const Scene& sc) { return sc.name == name; }))
            << "bench: the sweep scene '" << name << "' is not among the scenes run";

    std::error_code ec;
    fs::create_directories(options.out / "cache", ec);
    for (const char* f : {"results.json", "results.csv", "results.md", "report.html", "summary.txt"}) checkWritable(options.out / f);

    HeadlessContext context;
    const std::size_t framesPerRun = std::size_t(options.repeat) + 1;
    // Counted as if every method ran every combination; runs found redundant are dropped as they are.
    std::size_t totalRuns = 0;
    for (const Scene& scene : scenes) totalRuns += methods.size() * methodCombos(options, scene, true).size();
    Progress progress(totalRuns * framesPerRun);
    const SummaryKey key = summaryKey(options);

    std::vector<Row> rows;
    std::vector<Skip> skipped;
    std::vector<SceneReport> reports;
    std::string glRendererName = glRenderer(), timing;
    // Per method, learnt from its first frame with probes: whether it traces their layers; and
    // from its first frame, whether it uses probes at all.
    std::map<std::string, bool> tracesLayers, withoutProbes;

    for (std::size_t si = 0; si < scenes.size(); ++si) {
        const Scene& scene = scenes[si];
        SceneReport report;
        report.name = scene.name;
        report.description = describeScene(sceneArgs[si]);
        report.triangles = scene.triangleCount();
        const std::string source = probeSource(options, scene);

        const std::uint64_t refKey = referenceKey(scene, options.width, options.height, options.bounces);
        const fs::path cacheFile = cachePath(options.out, scene, options.width, options.height, options.bounces);
        std::optional<ReferenceFrame> reference = loadCachedReference(cacheFile, refKey);
        bool referenceFromDisk = reference.has_value();
        bool referenceStored = false;

        for (const std::string& method : methods) {
            const auto known = tracesLayers.find(method);
            const std::vector<Combo> combos =
                methodCombos(options, scene, known == tracesLayers.end() ? std::nullopt : std::optional(known->second));
            // The total counted every combination as for a method that traces layers.
            const std::size_t counted = methodCombos(options, scene, true).size();
            if (combos.size() < counted) progress.dropFrames((counted - combos.size()) * framesPerRun);
            std::vector<Row> methodRows;
            bool& probeless = withoutProbes[method];  // learnt from its first run on any scene
            // Frames that would repeat one already made: a method without probes gives the same
            // frame at every combination, one that reads one layer at every layer count.
            auto repeatsFrame = [&](const Combo& combo) {
                const auto blind = tracesLayers.find(method);
                return (probeless && !methodRows.empty()) ||
                       (blind != tracesLayers.end() && !blind->second && std::any_of(methodRows.begin(), methodRows.end(), [&](const Row& r) {
                            return r.probeSize == combo.probeSize && r.probeBudget == combo.budget;
                        }));
            };
            std::vector<bool> dropped(combos.size(), false);  // taken off the progress total already
            if (probeless)
                for (std::size_t cj = 1; cj < combos.size(); ++cj) {
                    dropped[cj] = true;
                    progress.dropFrames(framesPerRun);
                }
            for (std::size_t ci = 0; ci < combos.size(); ++ci) {
                const Combo& combo = combos[ci];
                if (repeatsFrame(combo)) {
                    if (!dropped[ci]) progress.dropFrames(framesPerRun);
                    continue;
                }
                const std::string what = scene.name + " · " + method + " · " + comboLabel(combo);
                const RenderOptions ro = comboOptions(options, method, combo);
                progress.status(what + " · set-up");
                const auto setupStart = Clock::now();
                std::unique_ptr<Renderer> renderer;
                try {
                    renderer = std::make_unique<Renderer>(scene, ro);
                } catch (const Error& e) {
                    // A method that refuses a scene (planar on a curved mirror) is noted, not fatal.
                    if (e.kind() != ErrorKind::Usage && e.kind() != ErrorKind::Input) throw;
                    const std::string reason = ci == 0 ? std::string(e.what()) : comboLabel(combo) + ": " + e.what();
                    skipped.push_back({scene.name, method, reason});
                    progress.dropFrames((combos.size() - ci) * framesPerRun);
                    progress.line("bench: " + scene.name + " · " + method + ": not run: " + reason);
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
                    storeCachedReference(cacheFile, refKey, *reference);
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
                const bool usesProbes = stats.probeSize > 0;
                probeless = !usesProbes;
                if (usesProbes) {
                    // Fewer layers than asked for: the method reads one (envmap, parallax). With
                    // one asked for it cannot tell; it is then taken to trace them.
                    if (!tracesLayers.count(method) && (stats.layers != combo.layers || combo.layers > 1))
                        tracesLayers[method] = stats.layers == combo.layers;
                    const auto t = tracesLayers.find(method);
                    row.tracesLayers = t == tracesLayers.end() || t->second;
                    row.probeBudget = combo.budget;
                    row.probeSource = source;
                }
                report.mirrorPixels = result.mirrorPixels;
                report.referenceMs = result.referenceMs;
                report.referenceSource = referenceFromDisk ? "cached in " + cacheFile.filename().string() : "traced";
                if (report.referenceImage.empty()) report.referenceImage = pngDataUrl(result.reference);
                if (key.holds(row)) report.images[method] = {pngDataUrl(result.image), pngDataUrl(result.error)};
                const std::string done = scene.name + " · " + method +
                                         (usesProbes ? " · " + comboLabel({row.probeSize, row.layers, row.probeBudget}) : "") +
                                         ": hit accuracy " + percent(row.hitAccuracy, 2) +
                                         (row.coverage ? ", coverage " + percent(*row.coverage, 1) : "") + ", reflection " +
                                         ms(row.passMedian("reflection")) + " ms, total " + ms(row.passMedian("total")) + " ms";
                methodRows.push_back(std::move(row));
                // What this run taught (no probes, one layer read) also says which of the runs to
                // come repeat a frame: off the total before the line, so that its count is right.
                for (std::size_t cj = ci + 1; cj < combos.size(); ++cj)
                    if (!dropped[cj] && repeatsFrame(combos[cj])) {
                        dropped[cj] = true;
                        progress.dropFrames(framesPerRun);
                    }
                progress.line("bench: [" + std::to_string(progress.done()) + "/" + std::to_string(progress.total()) + "] " + done +
                              "  (" + progress.timeText() + ")");
            }
            // Listed in sweep order whatever order they ran in.
            const auto at = [](const std::vector<int>& list, int v) {
                return std::find(list.begin(), list.end(), v) - list.begin();
            };
            std::stable_sort(methodRows.begin(), methodRows.end(), [&](const Row& a, const Row& b) {
                return std::tuple(at(options.probeSizes, a.probeSize), at(options.probeBudgets, a.probeBudget.value_or(0)),
                                  at(options.layers, a.layers)) <
                       std::tuple(at(options.probeSizes, b.probeSize), at(options.probeBudgets, b.probeBudget.value_or(0)),
                                  at(options.layers, b.layers));
            });
            for (Row& r : methodRows) rows.push_back(std::move(r));
        }
        reports.push_back(std::move(report));
    }
    progress.finish();
    for (const SceneReport& r : reports)
        if (r.mirrorPixels == 0)
            std::fprintf(stderr, "bench: warning: scene '%s': no mirror pixel in view at %dx%d; its rows count no ray and are left out of the summary\n",
                         r.name.c_str(), options.width, options.height);

    const std::vector<SummaryLine> summary = summarize(rows, methods, key);
    const double wallSeconds = std::chrono::duration<double>(Clock::now() - wallStart).count();
    const ReportInputs in{options, sceneArgs,      methods, rows,    reports,    skipped,    summary,
                          key,     glRendererName, timing,  started, cpuModel(), wallSeconds};

    const std::string text = summaryText(summary, key);
    writeFileAtomic(options.out / "results.json", resultsJson(in).dump(2) + "\n");
    writeFileAtomic(options.out / "results.csv", resultsCsv(rows));
    writeFileAtomic(options.out / "results.md", resultsMarkdown(in));
    writeFileAtomic(options.out / "summary.txt", text);
    writeFileAtomic(options.out / "report.html", reportHtml(in));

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
    command_->add_option("--layers", layers_,
                         "comma-separated depth layers per probe (1.." + std::to_string(kMaxProbeLayers) +
                             "), each a run of the methods that trace layers; envmap and parallax read one and run once")
        ->capture_default_str();
    command_->add_option("--probe-budgets", probeBudgets_,
                         "comma-separated automatic placement budgets (1.." + std::to_string(kMaxProbeBudget) +
                             "), each a run where the placement is automatic")
        ->capture_default_str();
    command_->add_option("--placement", placement_,
                         "where probes go without --probes: scene (the scene's own, else automatic), auto, view")
        ->capture_default_str();
    command_->add_option("--probes", probes_, "probe centres x,y,z[;x,y,z...] for every scene (default: see --placement)");
    command_->add_option("--unresolved", unresolved_, "cubemap tracing: rays no probe can decide: exact (BVH), envmap or flag")
        ->capture_default_str();
    command_->add_option("--self", self_, "cubemap tracing: reflector hits traced exactly (exact) or from the probes (probe)")
        ->capture_default_str();
    command_->add_option("--path", path_, "cubemap tracing: fragment pass or compute dispatch over compacted rays")
        ->capture_default_str();
    command_->add_option("--repeat", repeat_, "timed frames per run, after one warm-up frame")->capture_default_str();
    command_->add_option("--bounces", bounces_, "reflections a path may have, the first mirror's included")->capture_default_str();
    command_->add_flag("--quick", quick_,
                       "small and fast (CI): sphere-room,torus,planar at 64x64, probes 32,64, layers 1," +
                           std::to_string(kDefaultProbeLayers) + " on sphere-room (" + std::to_string(kDefaultProbeLayers) +
                           " elsewhere), 1 repeat; flags given explicitly still win (--scenes, --layers or "
                           "--probe-budgets: every scene sweeps)");
    command_->add_option("--out", out_, "output folder (results, report, reference cache)")->required();
    command_->add_option("--shader-dir", shaderDir_, "read shaders from this folder first (development)");
}

int BenchCommand::run() const {
    BenchOptions o;
    if (quick_) o = quickBenchOptions(o);
    const auto given = [&](const char* flag) { return command_->count(flag) > 0; };
    if (given("--scenes")) o.scenes = splitList(scenes_, "--scenes");
    // Sweeps or scenes asked for explicitly run on every scene.
    if (given("--scenes") || given("--layers") || given("--probe-budgets")) o.sweepScenes.clear();
    if (given("--methods")) o.methods = splitList(methods_, "--methods");
    if (given("--size") || !quick_) std::tie(o.width, o.height) = parseSize(size_, "--size", 8192);
    if (given("--probe-sizes") || !quick_) o.probeSizes = parseIntList(probeSizes_, "--probe-sizes", 1, 1 << 20);
    if (given("--layers") || !quick_) o.layers = parseIntList(layers_, "--layers", 1, kMaxProbeLayers);
    if (given("--probe-budgets") || !quick_) o.probeBudgets = parseIntList(probeBudgets_, "--probe-budgets", 1, kMaxProbeBudget);
    if (given("--repeat") || !quick_) o.repeat = repeat_;
    o.bounces = bounces_;
    o.self = self_;
    o.unresolved = unresolved_;
    o.path = path_;
    o.placement = placement_;
    // The same parser as `render --probes`; runBench checks the values (validateRenderOptions).
    if (!probes_.empty()) o.probes = parseVec3List(probes_, "--probes");
    o.out = out_;
    if (!shaderDir_.empty()) o.shaderDir = fs::path(shaderDir_);

    // The effective command, so a row of results can be reproduced exactly.
    const auto join = [](const std::vector<int>& v) {
        std::string s;
        for (int x : v) s += (s.empty() ? "" : ",") + std::to_string(x);
        return s;
    };
    std::string scenes, methods, probes;
    for (const std::string& s : o.scenes) scenes += (scenes.empty() ? "" : ",") + s;
    for (const std::string& m : o.methods) methods += (methods.empty() ? "" : ",") + m;
    for (const glm::vec3& p : o.probes) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "%s%g,%g,%g", probes.empty() ? "" : ";", double(p.x), double(p.y), double(p.z));
        probes += buf;
    }
    // A sweep on some scenes only has no flags but --quick's: it stands for its scenes and lists.
    const bool quickSweep = !o.sweepScenes.empty();
    o.commandLine = "cubetrace bench" + std::string(quickSweep ? " --quick" : "") +
                    (scenes.empty() || quickSweep ? std::string() : " --scenes " + scenes) +
                    (methods.empty() ? std::string() : " --methods " + methods) + " --size " + std::to_string(o.width) +
                    "x" + std::to_string(o.height) + " --probe-sizes " + join(o.probeSizes) +
                    (quickSweep ? std::string() : " --layers " + join(o.layers) + " --probe-budgets " + join(o.probeBudgets)) +
                    " --placement " + o.placement +
                    (probes.empty() ? std::string() : " --probes '" + probes + "'") + " --unresolved " + o.unresolved +
                    " --self " + o.self + " --path " + o.path + " --repeat " + std::to_string(o.repeat) + " --bounces " +
                    std::to_string(o.bounces) + " --out " + o.out.string();
    return runBench(o);
}

}  // namespace cubetrace::cli
