// Flags and the stats JSON shared by the tools that render (`cubetrace render|compare`,
// `cubetrace-view`), so the same flag means the same thing in each and a viewer screenshot's
// JSON reads like a render's.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string_view>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cubetrace/compare.h>
#include <cubetrace/renderer.h>
#include <cubetrace/scene.h>

namespace cubetrace::cli {

/// Flags that pick and adjust a scene: --scene, --camera-pos, --camera-target, --fov, --mirror.
struct SceneArgs {
    std::string scene = "sphere-room";
    std::string cameraPos, cameraTarget, cameraUp;
    std::optional<float> fov;
    std::vector<std::string> mirrors;

    /// `eyeNames`: the camera flags are --eye and --look (cubetrace glare: the driver's eye point
    /// and where it looks) instead of --camera-pos and --camera-target.
    void add(CLI::App* app, bool eyeNames = false);
    /// Loads the scene with the overrides applied; throws Error(Usage/Input).
    Scene load() const;
    /// The camera flags given, over the scene's own camera; throws Error(Usage).
    void applyCamera(Scene& scene) const;
};

/// Flags of one rendered frame: --method, --size, --probe-size, --bounces, ...
struct FrameArgs {
    std::string size = "512x512";
    int probeSize = 512;
    std::string method = std::string(kDefaultMethod);
    std::string probes;
    std::string shaderDir;
    int bounces = 3;
    std::string self = "exact", unresolved = "exact", path = "fragment";
    int steps = 256;
    int probeBudget = kDefaultProbeBudget;
    int layers = kDefaultProbeLayers;
    std::string placement = "scene";

    void add(CLI::App* app);
    /// The options the flags say, validated; throws Error(Usage) naming the flag.
    RenderOptions options() const;
};

/// Warns, on stderr, of each --probes centre outside the scene's bounds: such a probe sees the
/// scene from outside, a closed part of it as a few texels, and may answer rays inside it wrongly.
void warnOfProbesOutside(const Scene& scene, const RenderOptions& options);

/// The stats JSON of a frame: scene, camera, method, sizes, probes, ray counts, per-pass times.
nlohmann::json statsJson(const Scene& scene, const FrameStats& stats);

/// Parses the command line and runs `body`, turning failures into the tools' exit codes: a bad
/// flag is 2 (CLI11 prints why; --help and --version exit 0), an Error its kind's code with
/// "TOOL: error: ..." on stderr, anything else 1 ("TOOL: internal error: ...").
int runTool(std::string_view tool, CLI::App& app, int argc, char** argv, const std::function<int()>& body);

/// `cubetrace compare`'s metrics.json: the compared frame's stats JSON, the bounce budget and
/// the accuracy against the reference. The bench's rows start from it.
nlohmann::json metricsJson(const Scene& scene, const CompareResult& result, int bounces);

/// A JSON number, or null where it is not finite (PSNR of identical images).
nlohmann::json numberOrNull(double v);
/// A JSON number, or null where there is none (fetches or bytes of methods that count none).
nlohmann::json optionalNumber(const std::optional<double>& v);
/// {reason: rays} of RayCounts::unknownReasons, the reasons no ray had left out (an empty
/// object when the probes left none unknown): the stats JSON's and the bench rows'.
nlohmann::json unknownReasonsJson(const std::array<std::uint64_t, kUnknownReasons>& counts);

}  // namespace cubetrace::cli
