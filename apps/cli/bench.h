// `cubetrace bench`: every method on every scene, on the same rays, against the Embree
// reference — accuracy and cost as numbers (results.json, results.csv, results.md) and as a
// self-contained page of pictures and plots (report.html). docs/bench.md describes the output.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <glm/glm.hpp>

#include <cubetrace/renderer.h>

namespace cubetrace::cli {

struct BenchOptions {
    std::vector<std::string> scenes;   ///< built-in names or files; empty = every built-in scene
    std::vector<std::string> methods;  ///< empty = every method of reflectionMethods()
    int width = 256, height = 256;
    std::vector<int> probeSizes = {256, 512, 1024, 2048};
    /// Depth layers per probe to run each method that traces them at (the others read one).
    std::vector<int> layers = {kDefaultProbeLayers};
    /// Automatic placement budgets to run each probe method at (where the placement is automatic).
    std::vector<int> probeBudgets = {kDefaultProbeBudget};
    /// Scenes (by name) that run every layers and budget value; the others run the summary's
    /// only (SummaryKey). Empty: every scene sweeps. `--quick` sweeps one.
    std::vector<std::string> sweepScenes;
    int repeat = 5;   ///< timed frames after the warm-up frame
    int bounces = 3;  ///< reflections a path may have (methods and reference)
    /// Tracing options of every run, as RenderOptions has them (defaults: the renderer's).
    std::string self = RenderOptions{}.self, unresolved = RenderOptions{}.unresolved;
    std::string placement = RenderOptions{}.placement, path = RenderOptions{}.path;
    std::vector<glm::vec3> probes;  ///< explicit probe centres; empty = the placement decides
    std::filesystem::path out;
    std::optional<std::filesystem::path> shaderDir;
    std::string commandLine;  ///< recorded in the results
};

/// Scenes, size, probe sizes, layers and repeats of `--quick`: small enough for CI on two cores.
BenchOptions quickBenchOptions(BenchOptions options);

/// Runs the bench (needs no current GL context: it makes its own) and writes its files into
/// options.out. Progress goes to stderr, the summary table to stdout. Returns the exit code.
int runBench(const BenchOptions& options);

/// The `bench` subcommand: registers its flags on construction; run() when parsed().
class BenchCommand {
public:
    explicit BenchCommand(CLI::App& app);
    bool parsed() const { return command_->parsed(); }
    int run() const;

private:
    CLI::App* command_;
    std::string scenes_, methods_, size_ = "256x256", probeSizes_ = "256,512,1024,2048", out_, shaderDir_;
    std::string layers_ = std::to_string(kDefaultProbeLayers), probeBudgets_ = std::to_string(kDefaultProbeBudget);
    std::string self_ = RenderOptions{}.self, unresolved_ = RenderOptions{}.unresolved;
    std::string placement_ = RenderOptions{}.placement, probes_, path_ = RenderOptions{}.path;
    int repeat_ = 5, bounces_ = 3;
    bool quick_ = false;
};

}  // namespace cubetrace::cli
