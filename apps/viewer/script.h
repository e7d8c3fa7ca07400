// Viewer scripts: what `cubetrace-view --script FILE` does frame by frame, for tests and for
// reproducible captures. A script is plain text, one command per line:
//
//     # orbit the torus for 30 frames, then show what the rays cost
//     0-29   orbit 12            # 12 degrees about the camera target, every frame 0..29
//     15     screenshot out/mid.png
//     29     view fetches
//
// Each line is FRAMES VERB [ARGUMENTS...]; `#` starts a comment; blank lines are skipped.
// FRAMES is `N` (frame N, counted from 0), `N-M` (N to M inclusive), `N+` (N and every later
// frame) or `*` (every frame). On each frame the viewer applies the commands due, in file
// order, before it renders. Vectors are written `x,y,z` as on the command line. The verbs and
// their arguments are listed in docs/viewer.md and by scriptVerbs().
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

namespace cubetrace::viewer {

enum class Verb {
    CameraPos,       ///< camera-pos x,y,z
    CameraTarget,    ///< camera-target x,y,z
    Fov,             ///< fov DEGREES (1..179)
    Orbit,           ///< orbit DEGREES: turn the camera about its target, around the up axis
    Fly,             ///< fly forward|right|up DISTANCE: move camera and target together
    ResetCamera,     ///< reset-camera: the scene's own view
    Method,          ///< method NAME
    View,            ///< view KIND: final or a debug view (status, fetches, layer, normal, position, mirror, probes, unknown)
    Bounces,         ///< bounces N
    Unresolved,      ///< unresolved exact|envmap|flag
    Path,            ///< path fragment|compute
    Self,            ///< self exact|probe
    ProbeSize,       ///< probe-size N
    SelectMirror,    ///< select-mirror NAME|INDEX (index among the scene's mirrors, from 0)
    MirrorMove,      ///< mirror-move dx,dy,dz: move the selected mirror (world units)
    MirrorRotate,    ///< mirror-rotate rx,ry,rz: turn it about its centre (degrees, X then Y then Z)
    MirrorScale,     ///< mirror-scale FACTOR: scale it about its centre (> 0)
    ProbeAdd,        ///< probe-add x,y,z
    ProbeAddCamera,  ///< probe-add-camera: a probe at the camera position
    ProbeMove,       ///< probe-move INDEX x,y,z
    ProbeRemove,     ///< probe-remove INDEX
    ProbesAuto,      ///< probes-auto [BUDGET]: automatic placement of at most BUDGET probes (default kDefaultProbeBudget)
    Animate,         ///< animate on|off: the dynamic scene moves (orbit scene)
    Time,            ///< time SECONDS: where the dynamic scene is
    Rebake,          ///< rebake on|off: bake the probes every frame even when nothing moved
    Markers,         ///< markers on|off: probe markers drawn over the image
    Screenshot,      ///< screenshot PATH: PNG of the view after this frame, stats JSON beside it
};

struct ScriptCommand {
    int firstFrame = 0;
    int lastFrame = 0;  ///< inclusive; -1 = every frame from firstFrame on
    Verb verb = Verb::ResetCamera;
    std::string text;       ///< name / kind / policy / path / axis word ("forward") / "on"|"off"
    glm::vec3 vector{0.0f}; ///< the x,y,z argument
    float number = 0.0f;    ///< degrees, distance, factor, seconds
    int integer = 0;        ///< N, INDEX, COUNT
    int line = 0;           ///< 1-based line in the script, for messages
    bool on() const { return text == "on"; }
};

struct Script {
    std::string source;  ///< the file name (or "<script>") messages use
    std::vector<ScriptCommand> commands;
    /// The commands due on `frame`, in file order.
    std::vector<const ScriptCommand*> commandsAt(int frame) const;
    /// The largest frame number any command names (the N of `N+` included; `*` is 0), -1 for
    /// an empty script. Frames past it only run commands with FRAMES `N+` or `*`.
    int lastFrame() const;
};

/// Parses script text. Syntax errors throw Error(Usage) "SOURCE:LINE: what is wrong (the fix)",
/// e.g. unknown verbs (listing the valid ones), missing or extra arguments, numbers that are
/// not finite or out of range, frame ranges with M < N. Names (methods, mirrors, views) are
/// checked when the command runs, against the scene and the library.
Script parseScript(std::string_view text, std::string source = "<script>");

/// Reads and parses a file; a missing or unreadable file is Error(Input) naming it.
Script loadScript(const std::filesystem::path& path);

/// Every verb as written in scripts, with its argument synopsis, in the enum's order.
struct VerbInfo {
    Verb verb;
    std::string_view name;      ///< e.g. "mirror-move"
    std::string_view synopsis;  ///< e.g. "dx,dy,dz"
};
const std::vector<VerbInfo>& scriptVerbs();

}  // namespace cubetrace::viewer
