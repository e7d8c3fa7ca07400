#include "viewer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <tuple>

#include <glm/gtc/matrix_transform.hpp>

#include <cubetrace/debug_views.h>
#include <cubetrace/error.h>
#include <cubetrace/image_io.h>

#include "camera_control.h"
#include "gl/objects.h"
#include "passes/gpu_scene.h"
#include "scene/builtin_scenes.h"
#include "tool_args.h"

namespace cubetrace::viewer {

std::vector<std::string> viewKinds() {
    std::vector<std::string> out = {"final"};
    for (std::string_view k : debugViewKinds()) out.emplace_back(k);
    return out;
}

namespace {

// What needs a new renderer (programs, probe set) when it changes: everything but the size
// (Renderer::resize) and the probe list (Renderer::setProbes).
auto rendererKey(const RenderOptions& o) {
    return std::tie(o.probeSize, o.method, o.probeBudget, o.layers, o.placement, o.bounces, o.self, o.unresolved, o.path, o.steps, o.shaderDir,
                    o.rebakeEveryFrame);
}

std::string joined(const std::vector<std::string>& names) {
    std::string out;
    for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
    return out;
}

}  // namespace

/// A debug view's image: kept on the CPU for screenshots and uploaded for the window.
struct Viewer::DebugImage {
    Image image;
    gl::Texture texture;
    gl::Framebuffer framebuffer;

    void upload(Image next) {
        image = std::move(next);
        if (!texture || texture.desc().width != image.width || texture.desc().height != image.height) {
            texture = gl::Texture("viewer:debug view", {.format = GL_RGBA8, .width = image.width, .height = image.height});
            framebuffer = gl::Framebuffer("viewer:debug view");
            glNamedFramebufferTexture(framebuffer.id(), GL_COLOR_ATTACHMENT0, texture.id(), 0);
        }
        // Images run top to bottom, GL textures bottom to top: upload the rows reversed.
        const std::size_t row = std::size_t(image.width) * 4;
        std::vector<std::uint8_t> flipped(image.rgba.size());
        for (int y = 0; y < image.height; ++y)
            std::copy_n(image.rgba.begin() + std::ptrdiff_t(std::size_t(image.height - 1 - y) * row), row,
                        flipped.begin() + std::ptrdiff_t(std::size_t(y) * row));
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        glTextureSubImage2D(texture.id(), 0, 0, 0, image.width, image.height, GL_RGBA, GL_UNSIGNED_BYTE, flipped.data());
    }
};

Viewer::Viewer(Scene scene, RenderOptions options, std::string sceneSource)
    : scene_(std::make_unique<Scene>(std::move(scene))),
      sceneSource_(std::move(sceneSource)),
      options_(std::move(options)),
      debug_(std::make_unique<DebugImage>()) {
    // Probes are baked when an edit made them stale; the "re-bake every frame" toggle
    // (rebakeEveryFrame) marks them all stale each frame instead.
    options_.rebakeEveryFrame = false;
    validateRenderOptions(options_);
    loaded();
    renderer_ = std::make_unique<Renderer>(*scene_, options_);  // errors show at start, not at the first frame
}

Viewer::~Viewer() = default;

void Viewer::loaded() {
    homeCamera_ = scene_->camera;
    mirrors_.clear();
    for (std::size_t i = 0; i < scene_->meshes.size(); ++i)
        if (scene_->isMirror(scene_->meshes[i])) mirrors_.push_back(i);
    edits_.assign(mirrors_.size(), MirrorEdit{});
    loadedTransforms_.clear();
    for (std::size_t m : mirrors_) loadedTransforms_.push_back(scene_->meshes[m].worldFromObject);
    selected_ = mirrors_.empty() ? -1 : 0;
    animatedMesh_.reset();
    for (std::size_t i = 0; i < scene_->meshes.size(); ++i)
        if (scene_->meshes[i].name == builtin::kOrbitMovingName) animatedMesh_ = i;
    time_ = 0.0;
    changedMeshes_.clear();
}

void Viewer::openScene(const std::string& nameOrPath) {
    // Load it and build its renderer before anything changes: a scene that does not load, or
    // that the method refuses (planar and a curved mirror), leaves the viewer as it was.
    auto scene = std::make_unique<Scene>(loadScene(nameOrPath));
    RenderOptions options = options_;
    options.probes.clear();  // the old scene's probes mean nothing here
    auto renderer = std::make_unique<Renderer>(*scene, options);
    renderer_ = std::move(renderer);  // the old renderer goes before the scene it refers to
    scene_ = std::move(scene);
    frames_ = 0;
    options_ = std::move(options);
    sceneSource_ = nameOrPath;
    loaded();
}

void Viewer::resetCamera() { scene_->camera = homeCamera_; }

void Viewer::setOptions(const RenderOptions& requested) {
    RenderOptions options = requested;
    options.rebakeEveryFrame = false;
    validateRenderOptions(options);
    if (rendererKey(options) != rendererKey(options_)) {
        // Built before the old one goes: if the library refuses these options here (planar on a
        // curved mirror), the viewer keeps its renderer and its options.
        auto renderer = std::make_unique<Renderer>(*scene_, options);
        renderer_ = std::move(renderer);
        changedMeshes_.clear();  // the new renderer starts from the scene as it is
        frames_ = 0;
    } else {
        // Each of these leaves the renderer as it was when it throws.
        if (options.probes != options_.probes) renderer_->setProbes(options.probes);
        if (options.width != options_.width || options.height != options_.height) {
            renderer_->resize(options.width, options.height);
            frames_ = 0;  // the new targets hold no frame yet
        }
    }
    options_ = std::move(options);
}

void Viewer::setSize(int width, int height) {
    if (width == options_.width && height == options_.height) return;
    RenderOptions o = options_;
    o.width = width;
    o.height = height;
    setOptions(o);
}

// ---- mirrors ----------------------------------------------------------------------------------

void Viewer::selectMirror(int index) {
    CT_CHECK_AS(ErrorKind::Usage, index >= -1 && index < int(mirrors_.size()))
        << "mirror " << index << ": the scene has " << mirrors_.size() << " mirror(s)";
    selected_ = index;
}

void Viewer::selectMirror(const std::string& nameOrIndex) {
    std::vector<std::string> names;
    for (std::size_t i = 0; i < mirrors_.size(); ++i) {
        const std::string& name = scene_->meshes[mirrors_[i]].name;
        if (name == nameOrIndex || std::to_string(i) == nameOrIndex) return selectMirror(int(i));
        names.push_back(name);
    }
    throw Error(ErrorKind::Usage, "no mirror '" + nameOrIndex + "' (mirrors: " + (names.empty() ? "none" : joined(names)) +
                                      "; or an index from 0)");
}

void Viewer::setMirrorEdit(int index, const MirrorEdit& edit) {
    CT_CHECK_AS(ErrorKind::Usage, index >= 0 && index < int(mirrors_.size())) << "no mirror selected";
    CT_CHECK_AS(ErrorKind::Usage, std::isfinite(edit.scale) && edit.scale > 1e-4f && edit.scale < 1e4f)
        << "mirror scale " << edit.scale << ": must be between 1e-4 and 1e4";
    for (int a = 0; a < 3; ++a)
        CT_CHECK_AS(ErrorKind::Usage, std::isfinite(edit.offset[a]) && std::isfinite(edit.rotationDegrees[a]))
            << "mirror move and rotation must be finite";
    edits_[std::size_t(index)] = edit;
    applyMirrorEdit(index);
}

void Viewer::applyMirrorEdit(int index) {
    const std::size_t mesh = mirrors_[std::size_t(index)];
    const MirrorEdit& e = edits_[std::size_t(index)];
    Mesh& m = scene_->meshes[mesh];
    m.worldFromObject = loadedTransforms_[std::size_t(index)];
    const glm::vec3 center = scene_->worldBounds(m).center();
    glm::mat4 edit = glm::translate(glm::mat4(1.0f), center + e.offset);
    edit = glm::rotate(edit, glm::radians(e.rotationDegrees.z), glm::vec3(0, 0, 1));
    edit = glm::rotate(edit, glm::radians(e.rotationDegrees.y), glm::vec3(0, 1, 0));
    edit = glm::rotate(edit, glm::radians(e.rotationDegrees.x), glm::vec3(1, 0, 0));
    edit = glm::scale(edit, glm::vec3(e.scale));
    edit = glm::translate(edit, -center);
    m.worldFromObject = edit * loadedTransforms_[std::size_t(index)];
    changedMeshes_.insert(mesh);
}

// ---- probes -----------------------------------------------------------------------------------

std::vector<glm::vec3> Viewer::probes() const {
    if (!options_.probes.empty()) return options_.probes;
    return renderer_->probeCenters();  // where automatic placement put them
}

void Viewer::setProbes(std::vector<glm::vec3> centers) {
    CT_CHECK_AS(ErrorKind::Usage, !centers.empty())
        << "the probe list cannot be empty (probes-auto returns to automatic placement)";
    RenderOptions o = options_;
    o.probes = std::move(centers);
    setOptions(o);
}

void Viewer::addProbe(const glm::vec3& center) {
    std::vector<glm::vec3> list = probes();
    list.push_back(center);
    setProbes(std::move(list));
}

void Viewer::moveProbe(int index, const glm::vec3& center) {
    std::vector<glm::vec3> list = probes();
    CT_CHECK_AS(ErrorKind::Usage, index >= 0 && index < int(list.size())) << "probe " << index << ": there are " << list.size();
    list[std::size_t(index)] = center;
    setProbes(std::move(list));
}

void Viewer::removeProbe(int index) {
    std::vector<glm::vec3> list = probes();
    CT_CHECK_AS(ErrorKind::Usage, index >= 0 && index < int(list.size())) << "probe " << index << ": there are " << list.size();
    CT_CHECK_AS(ErrorKind::Usage, list.size() > 1) << "cannot remove the last probe (probes-auto places them automatically)";
    list.erase(list.begin() + index);
    setProbes(std::move(list));
}

void Viewer::autoProbes(int budget) {
    RenderOptions o = options_;
    o.probes.clear();
    o.placement = "auto";
    o.probeBudget = budget;
    setOptions(o);
}

void Viewer::setTime(double seconds) {
    CT_CHECK_AS(ErrorKind::Usage, animatedMesh_.has_value())
        << "scene " << scene_->name << " has nothing that moves by itself (the built-in orbit scene has)";
    CT_CHECK_AS(ErrorKind::Usage, std::isfinite(seconds) && seconds >= 0.0) << "time " << seconds << ": must be >= 0";
    time_ = seconds;
    builtin::setOrbitTime(*scene_, float(time_));
    changedMeshes_.insert(*animatedMesh_);
}

// ---- scripts ----------------------------------------------------------------------------------

void Viewer::apply(const ScriptCommand& c, const std::string& source) {
    const Camera before = scene_->camera;
    try {
        RenderOptions o = options_;
        auto selectedEdit = [&]() {
            CT_CHECK_AS(ErrorKind::Usage, selected_ >= 0) << "no mirror selected (the scene has none)";
            return edits_[std::size_t(selected_)];
        };
        switch (c.verb) {
            case Verb::CameraPos: scene_->camera.position = c.vector; break;
            case Verb::CameraTarget: scene_->camera.target = c.vector; break;
            case Verb::Fov: scene_->camera.fovYDegrees = c.number; break;
            case Verb::Orbit: orbitCamera(scene_->camera, c.number); break;
            case Verb::Fly:
                flyCamera(scene_->camera, c.text == "forward" ? c.number : 0.0f, c.text == "right" ? c.number : 0.0f,
                          c.text == "up" ? c.number : 0.0f);
                break;
            case Verb::ResetCamera: resetCamera(); break;
            case Verb::Method: o.method = c.text; setOptions(o); break;
            case Verb::Bounces: o.bounces = c.integer; setOptions(o); break;
            case Verb::Unresolved: o.unresolved = c.text; setOptions(o); break;
            case Verb::Path: o.path = c.text; setOptions(o); break;
            case Verb::Self: o.self = c.text; setOptions(o); break;
            case Verb::ProbeSize: o.probeSize = c.integer; setOptions(o); break;
            case Verb::View: {
                const std::vector<std::string> kinds = viewKinds();
                CT_CHECK_AS(ErrorKind::Usage, std::find(kinds.begin(), kinds.end(), c.text) != kinds.end())
                    << "view " << c.text << ": unknown (valid: " << joined(kinds) << ")";
                view = c.text;
                break;
            }
            case Verb::SelectMirror: selectMirror(c.text); break;
            case Verb::MirrorMove: {
                MirrorEdit e = selectedEdit();
                e.offset += c.vector;
                setMirrorEdit(selected_, e);
                break;
            }
            case Verb::MirrorRotate: {
                MirrorEdit e = selectedEdit();
                e.rotationDegrees += c.vector;
                setMirrorEdit(selected_, e);
                break;
            }
            case Verb::MirrorScale: {
                MirrorEdit e = selectedEdit();
                e.scale *= c.number;
                setMirrorEdit(selected_, e);
                break;
            }
            case Verb::ProbeAdd: addProbe(c.vector); break;
            case Verb::ProbeAddCamera: addProbe(scene_->camera.position); break;
            case Verb::ProbeMove: moveProbe(c.integer, c.vector); break;
            case Verb::ProbeRemove: removeProbe(c.integer); break;
            case Verb::ProbesAuto: autoProbes(c.integer); break;
            case Verb::Animate: animate = c.on(); break;
            case Verb::Time:
                setTime(c.number);
                clockSet_ = true;  // this frame shows that time: no step of the clock before it
                break;
            case Verb::Rebake: rebakeEveryFrame = c.on(); break;
            case Verb::Markers: markers = c.on(); break;
            case Verb::Screenshot: screenshotRequests_.emplace_back(c.text); break;
        }
        // A camera sitting on its target has no view direction. One looking along its up axis (a
        // plan view) is fine: the image takes another up (Camera::imageUp), as render's does.
        const Camera& cam = scene_->camera;
        CT_CHECK_AS(ErrorKind::Usage, glm::length(cam.target - cam.position) > 1e-6f)
            << "the camera would look nowhere: its position and target coincide";
    } catch (const Error& e) {
        scene_->camera = before;
        throw Error(e.kind(), source + ":" + std::to_string(c.line) + ": " + e.what());
    }
}

void Viewer::requestScreenshot(std::filesystem::path png) { screenshotRequests_.push_back(std::move(png)); }

std::vector<std::filesystem::path> Viewer::takeScreenshotRequests() { return std::exchange(screenshotRequests_, {}); }

// ---- frames -----------------------------------------------------------------------------------

void Viewer::renderFrame(double dt) {
    if (animatedMesh_ && animate && dt > 0.0 && !clockSet_) setTime(time_ + dt);
    clockSet_ = false;
    const auto updateStart = std::chrono::steady_clock::now();
    const bool updating = !changedMeshes_.empty();
    if (!changedMeshes_.empty()) {
        renderer_->meshesChanged(std::vector<std::size_t>(changedMeshes_.begin(), changedMeshes_.end()));
        changedMeshes_.clear();
    }
    cost.updateMs = updating ? std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - updateStart).count() : 0.0;
    if (rebakeEveryFrame) renderer_->invalidateProbes();
    const bool debugView = view != "final";
    FrameCapture capture;
    renderer_->renderFrame(&cost.stats, debugView ? &capture : nullptr);
    ++frames_;
    ++cost.framesSinceBake;
    for (const auto& [pass, ms] : cost.stats.timeMs) {
        if (pass == "bake") cost.framesSinceBake = 0;
        auto it = std::find_if(cost.lastMs.begin(), cost.lastMs.end(), [&](const auto& p) { return p.first == pass; });
        if (it == cost.lastMs.end())
            cost.lastMs.emplace_back(pass, ms);
        else
            it->second = ms;
    }
    if (debugView) debug_->upload(cubetrace::debugView(view, *scene_, capture, cost.stats, renderer_->readImage()));
}

unsigned Viewer::shownFramebuffer() const {
    return view == "final" ? renderer_->imageFramebuffer() : debug_->framebuffer.id();
}

Image Viewer::shownImage() const {
    CT_CHECK_AS(ErrorKind::Usage, frames_ > 0) << "no frame rendered yet: nothing to show";
    return view == "final" ? renderer_->readImage() : debug_->image;
}

void Viewer::screenshot(const std::filesystem::path& png) const {
    std::filesystem::path json = png;
    json.replace_extension(".json");
    if (png.has_parent_path()) {
        std::error_code ec;
        std::filesystem::create_directories(png.parent_path(), ec);  // a failure shows in checkWritable
    }
    checkWritable(png);
    checkWritable(json);
    writePng(png, shownImage());
    nlohmann::json j = cli::statsJson(*scene_, cost.stats);
    const RenderOptions& o = options_;
    j["viewer"] = {{"scene_source", sceneSource_},
                   {"view", view},
                   {"bounces", o.bounces},
                   {"self", o.self},
                   {"unresolved", o.unresolved},
                   {"path", o.path},
                   {"probe_budget", o.probeBudget},
                   {"placement", o.placement},
                   {"probes_automatic", o.probes.empty()},
                   {"steps", o.steps},
                   {"time_s", time_},
                   {"frame_ms", cost.frameMs},
                   {"scene_update_ms", cost.updateMs},
                   {"fps", cost.fps}};
    writeFileAtomic(json, j.dump(2) + "\n");
}

std::optional<glm::vec2> Viewer::project(const glm::vec3& world) const {
    // The near and far planes do not move a point across the image: any bounds will do.
    const Bounds unit{glm::vec3(-1.0f), glm::vec3(1.0f)};
    const CameraUniforms c = makeCameraUniforms(scene_->camera, unit, options_.width, options_.height);
    const glm::vec4 clip = c.clipFromWorld * glm::vec4(world, 1.0f);
    if (clip.w <= 1e-6f) return std::nullopt;
    const glm::vec2 ndc = glm::vec2(clip) / clip.w;
    if (glm::any(glm::greaterThan(glm::abs(ndc), glm::vec2(1.0f)))) return std::nullopt;
    return glm::vec2((ndc.x * 0.5f + 0.5f) * float(options_.width), (0.5f - ndc.y * 0.5f) * float(options_.height));
}

}  // namespace cubetrace::viewer
