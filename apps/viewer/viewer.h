// The viewer's state and what it does each frame, without a window: the scene and its edits
// (camera, mirror transforms, probes, the dynamic scene's clock), the render options, the
// renderer, the view shown and what the last frames cost. The window program (main.cpp) maps
// keys, mouse and the panel onto it; scripts drive it through apply(). Needs a current
// OpenGL 4.5 context.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <cubetrace/renderer.h>
#include <cubetrace/scene.h>

#include "script.h"

namespace cubetrace::viewer {

/// A mirror's edit, about the centre of its world bounds as loaded: scale, then rotate (degrees,
/// X then Y then Z), then move by `offset`.
struct MirrorEdit {
    glm::vec3 offset{0.0f};
    glm::vec3 rotationDegrees{0.0f};
    float scale = 1.0f;
};

/// "final" and the debug views (include/cubetrace/debug_views.h).
std::vector<std::string> viewKinds();

struct FrameCost {
    double frameMs = 0.0;  ///< wall time of the whole last frame, present included (set by the caller)
    double fps = 0.0;      ///< smoothed over the last frames
    /// CPU wall time of the last frame's scene update (moved meshes' vertices, the method's BVHs,
    /// probe placement), 0 when nothing changed: the part of a dynamic frame no pass shows.
    double updateMs = 0.0;
    FrameStats stats;      ///< the last frame's
    /// The last time each pass ran (bake and hierarchy run only when probes were stale).
    std::vector<std::pair<std::string, double>> lastMs;
    int framesSinceBake = 0;
};

class Viewer {
public:
    /// `sceneSource` is what --scene named (a built-in name or a path), kept for the stats.
    Viewer(Scene scene, RenderOptions options, std::string sceneSource);
    ~Viewer();
    Viewer(const Viewer&) = delete;
    Viewer& operator=(const Viewer&) = delete;

    // ---- scene ---------------------------------------------------------------------------
    /// Replaces the scene (File > Open, a built-in name or a .gltf/.glb/.obj path). On error
    /// (the file, or the method refusing the scene) the old scene stays and the Error propagates.
    void openScene(const std::string& nameOrPath);
    const Scene& scene() const { return *scene_; }
    const std::string& sceneSource() const { return sceneSource_; }
    Camera& camera() { return scene_->camera; }
    void resetCamera();

    // ---- options --------------------------------------------------------------------------
    const RenderOptions& options() const { return options_; }
    /// Validates and takes them; a change other than the size and the probe list builds a new
    /// renderer (programs, probes) at once. On any error (Error(Usage) naming the option, or a
    /// method refusing the scene) the viewer keeps its options and renderer.
    void setOptions(const RenderOptions& options);
    void setSize(int width, int height);

    // ---- mirrors --------------------------------------------------------------------------
    /// Mesh indices of the mirrors, in scene order.
    const std::vector<std::size_t>& mirrors() const { return mirrors_; }
    int selectedMirror() const { return selected_; }  ///< index into mirrors(), -1 if none
    void selectMirror(int index);
    /// By mesh name or by index into mirrors(); Error(Usage) listing the mirrors otherwise.
    void selectMirror(const std::string& nameOrIndex);
    const MirrorEdit& mirrorEdit(int index) const { return edits_.at(std::size_t(index)); }
    void setMirrorEdit(int index, const MirrorEdit& edit);

    // ---- probes ---------------------------------------------------------------------------
    /// Where the probes are (after automatic placement when no list was given).
    std::vector<glm::vec3> probes() const;
    bool probesAutomatic() const { return options_.probes.empty(); }
    /// A fixed list (the current probes become one on the first edit).
    void setProbes(std::vector<glm::vec3> centers);
    void addProbe(const glm::vec3& center);
    void moveProbe(int index, const glm::vec3& center);
    void removeProbe(int index);
    /// Automatic placement (--placement auto) of at most `budget` probes for the scene.
    void autoProbes(int budget);

    // ---- the dynamic scene --------------------------------------------------------------------
    /// Whether the scene has something that moves by itself (the orbit scene's orbiter).
    bool hasAnimation() const { return animatedMesh_.has_value(); }
    bool animate = true;         ///< advance the dynamic scene's clock each frame
    bool rebakeEveryFrame = false;  ///< bake the probes every frame even when nothing moved
    double time() const { return time_; }
    void setTime(double seconds);

    // ---- the view --------------------------------------------------------------------------
    std::string view = "final";
    bool markers = true;  ///< probe markers drawn by the window over the image

    /// Applies one script command (Error(Usage) "SOURCE:LINE: ..." when it cannot).
    void apply(const ScriptCommand& command, const std::string& source);
    /// A screenshot of the next frame (F2, File > Screenshot, the script's `screenshot`).
    void requestScreenshot(std::filesystem::path png);
    /// The screenshots asked for since the last call, taken by the caller after the frame.
    std::vector<std::filesystem::path> takeScreenshotRequests();

    /// Renders a frame: `dt` seconds advance the dynamic scene when animate is on. Leaves the
    /// image in the renderer's framebuffer (view "final") or in shownImage() (debug views).
    void renderFrame(double dt);
    /// The framebuffer to blit for the view shown (colour attachment 0, GL row order).
    unsigned shownFramebuffer() const;
    /// What the view shows, read back (row 0 = top): the PNG a screenshot writes.
    Image shownImage() const;
    /// Writes the view as a PNG and the frame's stats JSON beside it (same name, .json).
    void screenshot(const std::filesystem::path& png) const;

    FrameCost cost;
    /// Where a world point lands in the image, pixels from the top-left; nullopt behind the
    /// camera or outside the image.
    std::optional<glm::vec2> project(const glm::vec3& world) const;

private:
    void loaded();
    void applyMirrorEdit(int index);

    std::unique_ptr<Scene> scene_;
    std::string sceneSource_;
    Camera homeCamera_;
    RenderOptions options_;
    std::unique_ptr<Renderer> renderer_;  ///< always built for scene_ and options_ (mesh edits: at the next frame)
    int frames_ = 0;                      ///< frames rendered into renderer_'s current targets
    std::vector<std::size_t> mirrors_;
    std::vector<MirrorEdit> edits_;
    std::vector<glm::mat4> loadedTransforms_;  ///< per mirror, as loaded
    int selected_ = -1;
    std::optional<std::size_t> animatedMesh_;
    double time_ = 0.0;
    bool clockSet_ = false;  ///< a script set the time this frame: renderFrame does not step it
    std::set<std::size_t> changedMeshes_;  ///< edited since the last frame; the renderer is told then
    std::vector<std::filesystem::path> screenshotRequests_;
    struct DebugImage;
    std::unique_ptr<DebugImage> debug_;
};

}  // namespace cubetrace::viewer
