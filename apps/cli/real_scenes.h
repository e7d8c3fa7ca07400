// The bench's `real` scene set: models that Debian packages ship, each with one mesh or material
// made a mirror and a camera that shows it reflecting its neighbours. The files are never part of
// this repository: scripts/install-models.sh unpacks the packages (docs/bench.md, "Real models").
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include <cubetrace/scene.h>

#include "tool_args.h"

namespace cubetrace::cli {

struct RealScene {
    std::string_view name;     ///< `real:NAME` on the command line
    std::string_view package;  ///< the Debian package that ships the file
    std::string_view path;     ///< the file inside the package, from its root
    std::string_view mirror;   ///< the mesh or material made a mirror (`--mirror`)
    std::string_view what;     ///< one line for the report
    /// The view; unset: the file's own camera (glTF) or the loader's framing of its bounds.
    std::optional<glm::vec3> cameraPos = {}, cameraTarget = {};
    std::optional<float> fov = {};
    /// Up vector of the view, for files modelled with z up (no render flag sets it yet).
    std::optional<glm::vec3> cameraUp = {};
};

/// Every real scene, in the order `real` expands to.
const std::vector<RealScene>& realScenes();

/// The real scene an argument names (`real:NAME`), else nullptr. Throws Error(Usage) for
/// `real:` followed by an unknown name.
const RealScene* findRealScene(std::string_view arg);

/// A --scenes list with `real` replaced by every real scene (`real:NAME` each); other items
/// stay as they are. A real scene named twice runs once.
std::vector<std::string> expandRealScenes(const std::vector<std::string>& args);

/// Where the scene's file is: `$CUBETRACE_MODELS/<package>/<path>`, then
/// `/usr/local/share/cubetrace-models/<package>/<path>` (what scripts/install-models.sh makes),
/// then `/<path>` (the package installed with apt-get). Throws Error(Input) naming the script.
std::filesystem::path realScenePath(const RealScene& scene);

/// Loads the file with its mirror (or, when given, these mirror names instead) and camera
/// applied; the scene is named `real:NAME`.
Scene loadRealScene(const RealScene& scene, const std::vector<std::string>& mirrors = {});

/// The report's description: file, package, mirror and the `cubetrace render` flags of the view.
std::string describeRealScene(const RealScene& scene);

/// The scene of --scene for the tools: `real:NAME` is the bench's real model with its mirror
/// and view, which --mirror and the camera flags override; anything else SceneArgs::load.
Scene loadToolScene(const SceneArgs& args);

}  // namespace cubetrace::cli
