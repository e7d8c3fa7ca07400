// `cubetrace glare`: can a chrome part blind the driver? Traces the eye's view once per eye,
// then finds for every sun position which mirror pixels show the sun and the illuminance they
// send into the eye (docs/glare.md). Writes glare.png, glare.json and, for a sweep,
// glare_map.svg and glare.csv.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "tool_args.h"

namespace cubetrace::cli {

/// The `glare` subcommand: registers its flags on construction; run() when parsed().
class GlareCommand {
public:
    explicit GlareCommand(CLI::App& app);
    bool parsed() const { return command_->parsed(); }
    int run() const;

private:
    CLI::App* command_;
    SceneArgs scene_;
    FrameArgs frame_;
    std::string eyesFile_, sun_, sweep_, outDir_ = "out/glare";
    double sunLux_ = 100000.0, sunDiameter_ = 0.53;
    bool reference_ = false;
};

}  // namespace cubetrace::cli
