// cubetrace: the command-line tool. Thin: parses flags, loads a scene, renders through the
// library, writes files and prints a summary. Exit codes: 0 ok, 1 internal error, 2 bad usage,
// 3 bad input, 4 no suitable OpenGL.
#include <chrono>
#include <algorithm>
#include <cmath>

#include <unistd.h>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cubetrace/compare.h>
#include <cubetrace/debug_views.h>
#include <cubetrace/error.h>
#include <cubetrace/headless_context.h>
#include <cubetrace/image_io.h>
#include <cubetrace/renderer.h>
#include <cubetrace/scene.h>

#include "args.h"
#include "bench.h"
#include "glare.h"
#include "real_scenes.h"
#include "tool_args.h"

namespace ct = cubetrace;
namespace fs = std::filesystem;

namespace {

using ct::cli::FrameArgs;
using ct::cli::SceneArgs;
using ct::cli::statsJson;

void ensureParent(const fs::path& path) {
    if (path.has_parent_path()) {
        std::error_code ec;
        fs::create_directories(path.parent_path(), ec);  // a failure shows in checkWritable
    }
}

std::vector<std::string> splitList(const std::string& text) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (start <= text.size()) {
        const std::size_t comma = text.find(',', start);
        out.push_back(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return out;
}

int runRender(const SceneArgs& sceneArgs, const FrameArgs& frameArgs, std::string out, std::string statsPath,
              const std::string& debug) {
    const ct::RenderOptions options = frameArgs.options();
    const std::vector<std::string> debugKinds = debug.empty() ? std::vector<std::string>{} : splitList(debug);
    for (const std::string& kind : debugKinds)
        if (std::find(ct::debugViewKinds().begin(), ct::debugViewKinds().end(), kind) == ct::debugViewKinds().end()) {
            std::string valid;
            for (std::string_view k : ct::debugViewKinds()) valid += std::string(valid.empty() ? "" : ", ") + std::string(k);
            throw ct::Error(ct::ErrorKind::Usage, "--debug " + kind + ": unknown view (valid: " + valid + ")");
        }
    const auto start = std::chrono::steady_clock::now();
    const ct::Scene scene = ct::cli::loadToolScene(sceneArgs);
    ct::cli::warnOfProbesOutside(scene, options);
    if (out.empty()) {
        std::string stem = scene.name;
        std::replace(stem.begin(), stem.end(), ':', '-');  // real:NAME
        out = "out/" + stem + "-" + options.method + ".png";
    }
    if (statsPath.empty()) statsPath = fs::path(out).replace_extension(".json").string();
    auto debugPath = [&](const std::string& kind) {
        fs::path p(out);
        return (p.parent_path() / (p.stem().string() + "-" + kind + ".png")).string();
    };
    std::vector<std::string> outputs = {out, statsPath};
    for (const std::string& kind : debugKinds) outputs.push_back(debugPath(kind));
    for (const std::string& p : outputs) {
        ensureParent(p);
        ct::checkWritable(p);
    }

    ct::HeadlessContext context;
    ct::Renderer renderer(scene, options);
    ct::FrameStats stats;
    ct::FrameCapture capture;
    const ct::Image image = renderer.render(&stats, debugKinds.empty() ? nullptr : &capture);
    ct::writePng(out, image);
    for (const std::string& kind : debugKinds) ct::writePng(debugPath(kind), ct::debugView(kind, scene, capture, stats, image));
    const nlohmann::json j = statsJson(scene, stats);
    ct::writeFileAtomic(statsPath, j.dump(2) + "\n");
    const double wall = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

    std::printf("cubetrace %s — %s\n", CUBETRACE_VERSION, stats.glRenderer.c_str());
    std::printf("  scene     %s: %zu meshes, %zu triangles, %zu mirror(s)\n", scene.name.c_str(), scene.meshes.size(),
                scene.triangleCount(), scene.mirrorCount());
    std::printf("  method    %s, %dx%d", stats.method.c_str(), stats.width, stats.height);
    if (stats.probeSize) std::printf(", %zu probe(s) of %d²", stats.probes.size(), stats.probeSize);
    std::printf("\n  mirror    %zu pixels (%.1f %% of the image)\n", stats.mirrorPixels,
                100.0 * double(stats.mirrorPixels) / double(stats.width * stats.height));
    std::printf("  time      ");
    for (const auto& [name, ms] : stats.timeMs) std::printf("%s %.1f ms  ", name.c_str(), ms);
    std::printf("(%s; wall %.0f ms incl. setup)\n", stats.timing.c_str(), wall);
    std::printf("  wrote     %s, %s", out.c_str(), statsPath.c_str());
    for (const std::string& kind : debugKinds) std::printf(", %s", debugPath(kind).c_str());
    std::printf("\n");
    return 0;
}

int runCompare(const SceneArgs& sceneArgs, const FrameArgs& frameArgs, const std::string& outDir) {
    const ct::RenderOptions options = frameArgs.options();
    const ct::Scene scene = ct::cli::loadToolScene(sceneArgs);
    ct::cli::warnOfProbesOutside(scene, options);
    const fs::path dir(outDir);
    std::error_code ec;
    fs::create_directories(dir, ec);
    for (const char* name : {"image.png", "reference.png", "error.png", "metrics.json"}) ct::checkWritable(dir / name);

    ct::HeadlessContext context;
    const bool tty = isatty(fileno(stderr));
    const ct::CompareResult r = ct::compareWithReference(scene, options, {
        .bounces = options.bounces,
        .progress = [&](std::size_t done, std::size_t total) {
            if (tty && total > 0) std::fprintf(stderr, "\r  reference %zu / %zu rays", done, total);
            if (tty && done == total) std::fprintf(stderr, "\n");
        }});
    ct::writePng(dir / "image.png", r.image);
    ct::writePng(dir / "reference.png", r.reference);
    ct::writePng(dir / "error.png", r.error);

    const nlohmann::json j = ct::cli::metricsJson(scene, r, options.bounces);
    ct::writeFileAtomic(dir / "metrics.json", j.dump(2) + "\n");

    std::printf("cubetrace compare — %s on %s, %dx%d, %zu mirror pixels, bounces %d\n", r.stats.method.c_str(),
                scene.name.c_str(), r.stats.width, r.stats.height, r.mirrorPixels, options.bounces);
    if (r.mirrorPixels == 0)
        std::fprintf(stderr, "cubetrace: warning: no mirror pixel in view: nothing was traced, and the figures below count "
                             "no ray (make a mesh or material a mirror with --mirror NAME)\n");
    // Shares with their ray counts: at 512² one false hit is 0.00001, which four decimals hide.
    const auto share = [&](const char* name, double v) {
        std::printf("  %-22s %10.4f  (%.0f rays)\n", name, v, std::round(v * double(r.mirrorPixels)));
    };
    share("hit accuracy (1 %)", r.hitAccuracy);
    share("hit accuracy (0.1 %)", r.hitAccuracyStrict);
    share("false hits", r.falseHits);
    share("missed hits", r.missedHits);
    share("unresolved", r.unresolved);
    std::printf("  %-22s %10.3f\n", "MAE (0..255)", r.mae);
    if (std::isfinite(r.psnrDb))
        std::printf("  %-22s %10.2f\n", "PSNR (dB)", r.psnrDb);
    else
        std::printf("  %-22s %10s\n", "PSNR (dB)", "inf");
    std::printf("  %-22s %10.4f\n", "SSIM", r.ssim);
    if (r.bytesPerRay) std::printf("  %-22s %10.0f\n", "bytes per ray", *r.bytesPerRay);
    for (const auto& [name, ms] : r.stats.timeMs) std::printf("  %-22s %10.1f ms\n", (name + " time").c_str(), ms);
    // One frame, the renderer's first: its times include first-use costs (programs linked and
    // textures allocated on first use, caches cold).
    std::printf("  (the pass times are of one cold frame, first-use costs included: `cubetrace bench` times warm frames)\n");
    std::printf("  %-22s %10.1f ms (%.2f M rays/s)\n", "reference (Embree)", r.referenceMs, r.referenceRaysPerSecond * 1e-6);
    std::printf("  wrote %s/{image,reference,error}.png, metrics.json\n", dir.string().c_str());
    return 0;
}

int runScenes() {
    for (const ct::BuiltinSceneInfo& s : ct::builtinScenes())
        std::printf("%-12s %.*s\n", std::string(s.name).c_str(), int(s.description.size()), s.description.data());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"cubetrace: accurate mirror reflections on curved surfaces by cubemap tracing"};
    app.set_version_flag("--version", std::string("cubetrace ") + CUBETRACE_VERSION);
    app.require_subcommand(1);

    SceneArgs sceneArgs;
    FrameArgs frameArgs;
    std::string out, statsPath;
    CLI::App* render = app.add_subcommand("render", "render a scene to a PNG and a stats JSON");
    sceneArgs.add(render);
    frameArgs.add(render);
    render->add_option("--out", out, "output PNG (default out/<scene>-<method>.png)");
    render->add_option("--stats", statsPath, "stats JSON (default: the PNG's path with .json)");
    std::string debug;
    std::string views;
    for (std::string_view k : cubetrace::debugViewKinds()) views += std::string(views.empty() ? "" : ", ") + std::string(k);
    render->add_option("--debug", debug, "also write debug views beside the PNG (<out>-<view>.png): " + views + " (comma-separated)");

    SceneArgs compareSceneArgs;
    FrameArgs compareFrameArgs;
    std::string outDir = "out/compare";
    CLI::App* compare = app.add_subcommand("compare", "measure a method against the exact (Embree) reference on the same rays");
    compareSceneArgs.add(compare);
    compareFrameArgs.add(compare);
    compare->add_option("--out-dir", outDir, "folder for image.png, reference.png, error.png, metrics.json")
        ->capture_default_str();

    CLI::App* scenes = app.add_subcommand("scenes", "list the built-in scenes");
    CLI::App* methods = app.add_subcommand("methods", "list the reflection methods");
    ct::cli::BenchCommand bench(app);
    ct::cli::GlareCommand glare(app);

    return ct::cli::runTool("cubetrace", app, argc, argv, [&] {
        if (render->parsed()) return runRender(sceneArgs, frameArgs, out, statsPath, debug);
        if (compare->parsed()) return runCompare(compareSceneArgs, compareFrameArgs, outDir);
        if (bench.parsed()) return bench.run();
        if (glare.parsed()) return glare.run();
        if (scenes->parsed()) return runScenes();
        if (methods->parsed()) {
            for (const ct::MethodInfo& m : ct::reflectionMethods())
                std::printf("%-16s %.*s\n", std::string(m.name).c_str(), int(m.description.size()), m.description.data());
        }
        return 0;
    });
}
