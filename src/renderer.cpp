// One frame, in order: G-buffer, probe bake, the chosen reflection method, compose.
#include <cubetrace/renderer.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <optional>
#include <utility>

#include <cubetrace/error.h>
#include <cubetrace/headless_context.h>

#include "gl/state.h"
#include "gl/timer.h"
#include "methods/method.h"
#include "passes/compose.h"
#include "passes/gbuffer.h"
#include "passes/gpu_scene.h"
#include "passes/host_gbuffer.h"
#include "passes/probe_hierarchy.h"
#include "passes/probes.h"
#include "passes/ray_stats.h"
#include "probe_placement.h"
#include "util/finite.h"

namespace cubetrace {

namespace {
constexpr int kMaxImageSize = 8192;
constexpr int kMaxProbeSize = 4096;
}  // namespace

std::string_view unknownReasonName(UnknownReason reason) {
    switch (reason) {
        case UnknownReason::None: return "none";
        case UnknownReason::BehindLayers: return "behind_layers";
        case UnknownReason::Solid: return "solid";
        case UnknownReason::Silhouette: return "silhouette";
        case UnknownReason::Precision: return "precision";
        case UnknownReason::Beside: return "beside";
        case UnknownReason::Hidden: return "hidden";
        case UnknownReason::Receding: return "receding";
        case UnknownReason::FromBehind: return "from_behind";
        case UnknownReason::Steps: return "steps";
    }
    return "none";
}

double probeBytes(std::size_t count, int size, int layers) {
    // Per texel of a face and layer (src/passes/probes.h): radiance RGBA16F 8, surface RG32UI 8,
    // and the RGBA32UI hierarchy's atlas of levels >= 1, 16 bytes per 8/3 texels. Once per
    // texel: layer 0's distance R32F 4 and the bake's depth 4.
    const double perLayer = 2.0 * double(kProbeTexelBytes) + double(kProbeHierarchyTexelBytes) * 3.0 / 8.0;
    const double once = 4.0 + 4.0;
    return double(count) * 6.0 * double(size) * double(size) * (perLayer * double(layers) + once);
}

namespace {
void checkProbeBudget(std::size_t count, int size, int layers) {
    CT_CHECK_AS(ErrorKind::Usage, count <= std::size_t(kMaxProbes))
        << count << " probes: at most " << kMaxProbes << " (a smaller --probe-budget, or a shorter --probes list)";
    CT_CHECK_AS(ErrorKind::Usage, probeBytes(count, size, layers) <= kMaxProbeBytes)
        << count << " probes of " << size << "² with " << layers << " layers take "
        << probeBytes(count, size, layers) / (1024.0 * 1024.0 * 1024.0) << " GiB, more than the "
        << kMaxProbeBytes / (1024.0 * 1024.0 * 1024.0) << " GiB allowed: use a smaller --probe-size, fewer --layers or fewer probes";
}
}  // namespace

void validateRenderOptions(const RenderOptions& o) {
    CT_CHECK_AS(ErrorKind::Usage, o.width >= 1 && o.width <= kMaxImageSize && o.height >= 1 && o.height <= kMaxImageSize)
        << "--size " << o.width << "x" << o.height << ": each side must be 1.." << kMaxImageSize;
    CT_CHECK_AS(ErrorKind::Usage, o.probeSize >= 1 && o.probeSize <= kMaxProbeSize)
        << "--probe-size " << o.probeSize << ": must be 1.." << kMaxProbeSize;
    // The min/max hierarchy halves the face down to one texel (ProbeHierarchyPass).
    CT_CHECK_AS(ErrorKind::Usage, o.method != "cubetrace" || std::has_single_bit(unsigned(o.probeSize)))
        << "--probe-size " << o.probeSize << ": the hierarchical method (cubetrace) needs a power of two, e.g. "
        << std::bit_floor(unsigned(o.probeSize));
    CT_CHECK_AS(ErrorKind::Usage, o.bounces >= 1 && o.bounces <= 8) << "--bounces " << o.bounces << ": must be 1..8";
    CT_CHECK_AS(ErrorKind::Usage, o.self == "exact" || o.self == "probe") << "--self " << o.self << ": must be exact or probe";
    CT_CHECK_AS(ErrorKind::Usage, o.unresolved == "exact" || o.unresolved == "envmap" || o.unresolved == "flag")
        << "--unresolved " << o.unresolved << ": must be exact, envmap or flag";
    CT_CHECK_AS(ErrorKind::Usage, o.path == "fragment" || o.path == "compute") << "--path " << o.path << ": must be fragment or compute";
    CT_CHECK_AS(ErrorKind::Usage, o.probeBudget >= 1 && o.probeBudget <= kMaxProbeBudget)
        << "--probe-budget " << o.probeBudget << ": must be 1.." << kMaxProbeBudget;
    CT_CHECK_AS(ErrorKind::Usage, o.layers >= 1 && o.layers <= kMaxProbeLayers) << "--layers " << o.layers << ": must be 1.." << kMaxProbeLayers;
    CT_CHECK_AS(ErrorKind::Usage, o.placement == "scene" || o.placement == "auto" || o.placement == "view")
        << "--placement " << o.placement << ": must be scene, auto or view";
    CT_CHECK_AS(ErrorKind::Usage, o.steps >= 2 && o.steps <= 65536) << "--steps " << o.steps << ": must be 2..65536";
    for (const glm::vec3& c : o.probes)
        CT_CHECK_AS(ErrorKind::Usage, std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z))
            << "--probes: probe centres must be finite";
    checkProbeBudget(std::max<std::size_t>(o.probes.size(), 1), o.probeSize, o.layers);
    bool known = false;
    for (const MethodInfo& m : reflectionMethods()) known |= m.name == o.method;
    if (!known) {
        std::string valid;
        for (const MethodInfo& m : reflectionMethods()) valid += std::string(valid.empty() ? "" : ", ") + std::string(m.name);
        throw Error(ErrorKind::Usage, "--method " + o.method + ": unknown method (valid: " + valid + ")");
    }
}

namespace {
// The shader files, with the host's surface shading in place of cubetrace's where it gave one;
// that is compiled on its own first, so that a mistake in it is a Usage error naming it.
gl::ShaderSources shaderSources(const RenderOptions& o) {
    gl::ShaderSources sources(o.shaderDir);
    if (o.surfaceShading.empty()) return sources;
    sources.replace("common/surface_shading.glsl", o.surfaceShading);
    try {
        (void)gl::buildProgram(sources, {.label = "surface shading check", .stages = {"surface_shading_check.comp.glsl"}});
    } catch (const Error& e) {
        throw Error(ErrorKind::Usage, std::string("RenderOptions::surfaceShading (common/surface_shading.glsl) must define "
                                                  "vec3 surfaceShading(vec3 albedo, vec3 n, vec3 position, uint material): ") +
                                          e.what());
    }
    return sources;
}
}  // namespace

struct Renderer::Impl {
    const Scene& scene;
    RenderOptions options;
    gl::ShaderSources shaders;
    GBufferPass gbufferPass;
    ProbeBakePass bakePass;
    ProbeHierarchyPass hierarchyPass;
    ComposePass composePass;
    RayStatsPass rayStatsPass;
    std::optional<HostGBufferPass> hostGBufferPass;  ///< made by the first traceHostFrame
    GBuffer gbuffer;
    ReflectionTarget reflection;
    ComposeTarget composed;
    // What depends on the scene's content, rebuilt by setUpScene().
    std::unique_ptr<GpuScene> gpuScene;
    std::unique_ptr<ReflectionMethod> method;
    std::optional<ProbeSet> probes;
    /// Per probe, the faces to bake on the next frame (bit f; kAllFaces: the whole probe).
    std::vector<std::uint32_t> stale;
    std::vector<glm::vec3> autoCenters;  ///< the last automatic placement (empty: none yet)
    Bounds bounds;            ///< the scene's world bounds, kept with the GPU copy

    Impl(const Scene& s, const RenderOptions& o)
        : scene(s),
          options(o),
          shaders(shaderSources(o)),
          gbufferPass(shaders),
          bakePass(shaders),
          hierarchyPass(shaders),
          composePass(shaders),
          rayStatsPass(shaders),
          gbuffer(gbufferPass.makeTarget(o.width, o.height)),
          reflection(makeReflectionTarget(o.width, o.height)),
          composed(composePass.makeTarget(o.width, o.height)) {
        setUpScene();
    }

    void setUpScene() {
        validateScene(scene);
        // The scene's own probes are checked before anything is dropped: a failed call leaves
        // the renderer as it was (it used to be left without probes, every later frame failing).
        const std::vector<glm::vec3> given = givenCenters();
        if (method && method->usesProbes() && scene.mirrorCount() > 0 && !given.empty())
            checkProbeBudget(given.size(), options.probeSize, layers());
        probes.reset();  // drop the old scene's GPU data before building the new one's
        autoCenters.clear();
        gpuScene.reset();
        gpuScene = std::make_unique<GpuScene>(scene);
        bounds = scene.worldBounds();
        if (!method)
            method = makeReflectionMethod(options.method, shaders, scene, options);
        else
            method->prepare(scene);  // programs stay compiled
        placeProbes({});
    }

    /// The probe centres given rather than placed: RenderOptions::probes, else (placement
    /// "scene") the scene's own; empty: automatic placement decides.
    std::vector<glm::vec3> givenCenters() const {
        if (!options.probes.empty() || options.placement != "scene") return options.probes;
        return scene.probes;
    }

    /// A mesh that changed, with its bounds before the change.
    struct ChangedMesh {
        std::size_t mesh;
        Bounds before;
    };

    /// (Re)places the probes and marks stale what no longer holds: new or moved probes and
    /// probes whose left-out meshes changed (every face), and of the other probes, the faces
    /// through which a changed mesh could be seen before or after its change.
    void placeProbes(const std::vector<ChangedMesh>& changedMeshes) {
        // A scene without mirrors has no reflection to compute: no probes, no trace.
        if (!method->usesProbes() || scene.mirrorCount() == 0) {
            probes.reset();
            stale.clear();
            return;
        }
        std::vector<glm::vec3> centers = givenCenters();
        if (centers.empty()) {
            // Automatic placement follows the mirrors: what they reflect is sampled once per
            // mirror pose, so a box moving past (the orbit scene) re-bakes probes, never moves them.
            const bool mirrorMoved = changedMeshes.empty() || std::any_of(changedMeshes.begin(), changedMeshes.end(), [&](const ChangedMesh& c) {
                                         return scene.isMirror(scene.meshes[c.mesh]);
                                     });
            if (autoCenters.empty() || mirrorMoved)
                autoCenters = cubetrace::placeProbes(
                    scene, {.budget = options.probeBudget,
                            .layers = layers(),
                            .viewDependent = options.placement == "view",
                            .probeSize = options.probeSize});
            centers = autoCenters;
        }
        checkProbeBudget(centers.size(), options.probeSize, layers());
        std::vector<Probe> next = makeProbes(scene, centers, method->probesExcludeMirrors());
        // A set of another size is made anew.
        if (!probes || probes->probes.size() != next.size()) {
            probes.reset();
            probes = bakePass.makeTarget(scene, std::move(next), options.probeSize, layers());
            stale.assign(probes->probes.size(), kAllFaces);
            return;
        }
        // Another far plane (the scene or the probes' box grew or shrank) changes what every
        // bake clips and how far the trace goes (cubetrace-linear's steps): all are baked
        // again, as a new set would be.
        if (const float far = probeFarPlane(bounds, next); far != probes->far) {
            probes->far = far;
            probes->near = far * kProbeNearFraction;
            stale.assign(stale.size(), kAllFaces);
        }
        for (std::size_t i = 0; i < next.size(); ++i) {
            const Probe& before = probes->probes[i];
            if (before.center != next[i].center || before.excludedMeshes != next[i].excludedMeshes) {
                stale[i] = kAllFaces;
                continue;
            }
            // A face that sees neither where the mesh was nor where it is now holds the same. A
            // mesh the probe leaves out (a mirror around it, --self probe) is not in its bake,
            // but the silhouette pass's exact rays still meet it: every face of that probe.
            for (const ChangedMesh& c : changedMeshes) {
                const bool leftOut = std::find(next[i].excludedMeshes.begin(), next[i].excludedMeshes.end(), c.mesh) != next[i].excludedMeshes.end();
                if (!leftOut)
                    stale[i] |= cubeFacesReached(c.before, next[i].center) | cubeFacesReached(gpuScene->meshBounds(c.mesh), next[i].center);
                else if (method->refinesProbes() && !method->probesExcludeMirrors())
                    stale[i] = kAllFaces;
            }
        }
        probes->probes = std::move(next);
    }

    /// Depth layers the probes get: methods that trace them take RenderOptions::layers, the
    /// others read layer 0 only.
    int layers() const { return method->tracesProbeLayers() ? options.layers : 1; }

    struct Baked {
        std::size_t probes = 0, faces = 0;
    };

    /// Bakes what must be baked this frame: the stale faces of each probe.
    Baked bake(gl::PassTimer& timer) {
        if (!probes) return {};
        if (options.rebakeEveryFrame) stale.assign(stale.size(), kAllFaces);
        Baked baked;
        for (std::uint32_t faces : stale) {
            baked.probes += faces != 0;
            baked.faces += std::size_t(std::popcount(faces));
        }
        if (baked.faces == 0) return {};
        const bool all = baked.faces == 6 * stale.size();
        timer.begin("bake");
        bakePass.run(*gpuScene, *probes, all ? nullptr : &stale);
        timer.end();
        if (method->refinesProbes()) {
            timer.begin("silhouettes");
            method->probesBaked(*gpuScene, *probes, all ? nullptr : &stale);
            timer.end();
        }
        if (method->usesHierarchy()) {
            timer.begin("hierarchy");
            hierarchyPass.run(*probes, all ? nullptr : &stale);
            timer.end();
        }
        stale.assign(stale.size(), 0u);
        return baked;
    }

    /// The probes (bake) and the reflection pass over the G-buffer as it is now: the part of a
    /// frame that renderFrame and traceHostFrame share.
    Baked bakeAndTrace(gl::PassTimer& timer) {
        const Baked baked = bake(timer);
        timer.begin("reflection");
        const float zero[4] = {0, 0, 0, 0};
        glClearNamedFramebufferfv(reflection.framebuffer.id(), GL_COLOR, 0, zero);
        glClearNamedFramebufferfv(reflection.framebuffer.id(), GL_COLOR, 1, zero);
        const GLuint zeroInfo[4] = {0, 0, 0, 0};
        glClearNamedFramebufferuiv(reflection.framebuffer.id(), GL_COLOR, 2, zeroInfo);
        if (scene.mirrorCount() > 0) method->trace({*gpuScene, gbuffer, probes ? &*probes : nullptr}, reflection);
        timer.end();
        return baked;
    }

    void fillStats(FrameStats& stats, const Baked& baked, gl::PassTimer& timer) {
        stats.method = options.method;
        stats.width = options.width;
        stats.height = options.height;
        stats.probeSize = probes ? options.probeSize : 0;
        stats.layers = probes ? probes->layers : 0;
        stats.countsFetches = method->countsFetches();
        stats.probeBytes = probes ? probeBytes(probes->probes.size(), probes->size, probes->layers) : 0.0;
        stats.probes.clear();
        if (probes)
            for (const Probe& p : probes->probes) stats.probes.push_back(p.center);
        stats.rays = rayStatsPass.run(gbuffer, reflection, method->countsBytes());
        // One entry per layer of the set, the deeper ones that answered nothing included.
        if (probes && method->tracesProbeLayers() && stats.rays.layerHits.size() < std::size_t(probes->layers))
            stats.rays.layerHits.resize(std::size_t(probes->layers), 0);
        stats.mirrorPixels = std::size_t(stats.rays.mirror);
        stats.probesBaked = baked.probes;
        stats.facesBaked = baked.faces;
        stats.timeMs = timer.results();
        stats.timing = timer.modeName();
        stats.glRenderer = glRenderer();
    }
};

// Every public member that touches GL takes a gl::StateGuard: the host's context state is as
// it was before the call, and the passes find the state they assume (gl/state.h).
Renderer::Renderer(const Scene& scene, const RenderOptions& options) {
    validateRenderOptions(options);
    const gl::StateGuard guard;
    impl_ = std::make_unique<Impl>(scene, options);
}

Renderer::~Renderer() = default;

void Renderer::sceneChanged() {
    const gl::StateGuard guard;
    impl_->setUpScene();
}

void Renderer::meshesChanged(const std::vector<std::size_t>& meshes) {
    const gl::StateGuard guard;
    Impl& r = *impl_;
    for (std::size_t m : meshes)
        CT_CHECK_AS(ErrorKind::Usage, m < r.scene.meshes.size()) << "mesh " << m << ": the scene has " << r.scene.meshes.size();
    validateScene(r.scene);
    // Meshes added or removed: the GPU scene holds another count (and a new mesh no bounds).
    if (r.scene.meshes.size() != r.gpuScene->meshCount()) return sceneChanged();
    std::vector<Impl::ChangedMesh> changed;
    for (std::size_t m : meshes) {
        changed.push_back({m, r.gpuScene->meshBounds(m)});
        if (!r.gpuScene->updateMesh(m)) return sceneChanged();  // the mesh changed shape: rebuild all
    }
    r.bounds = r.scene.worldBounds();
    r.method->meshesChanged(r.scene, meshes);
    r.placeProbes(changed);
}

void Renderer::materialsChanged() {
    const gl::StateGuard guard;
    Impl& r = *impl_;
    validateScene(r.scene);
    if (!r.gpuScene->updateMaterials()) return sceneChanged();  // textures or mirrors changed: rebuild all
    invalidateProbes();
}

void Renderer::setProbes(std::vector<glm::vec3> centers) {
    const gl::StateGuard guard;
    Impl& r = *impl_;
    RenderOptions next = r.options;
    next.probes = std::move(centers);
    validateRenderOptions(next);
    // placeProbes checks the placed count before it changes anything: on an error the old
    // probes and options stay.
    RenderOptions before = std::exchange(r.options, std::move(next));
    try {
        r.placeProbes({});
    } catch (...) {
        r.options = std::move(before);
        throw;
    }
}

void Renderer::resize(int width, int height) {
    const gl::StateGuard guard;
    Impl& r = *impl_;
    if (width == r.options.width && height == r.options.height) return;
    RenderOptions next = r.options;
    next.width = width;
    next.height = height;
    validateRenderOptions(next);
    r.options = std::move(next);
    r.gbuffer = r.gbufferPass.makeTarget(width, height);
    r.reflection = makeReflectionTarget(width, height);
    r.composed = r.composePass.makeTarget(width, height);
}

std::vector<glm::vec3> Renderer::probeCenters() const {
    std::vector<glm::vec3> out;
    if (impl_->probes)
        for (const Probe& p : impl_->probes->probes) out.push_back(p.center);
    return out;
}

void Renderer::invalidateProbes() { impl_->stale.assign(impl_->stale.size(), kAllFaces); }

const RenderOptions& Renderer::options() const { return impl_->options; }

unsigned Renderer::imageFramebuffer() const { return impl_->composed.framebuffer.id(); }

Image Renderer::readImage() const {
    const gl::StateGuard guard;
    const Impl& r = *impl_;
    return {r.options.width, r.options.height, ComposePass::readTopDown(r.composed)};
}

Image Renderer::render(FrameStats* stats, FrameCapture* capture) {
    renderFrame(stats, capture);
    return readImage();
}

void Renderer::renderFrame(FrameStats* stats, FrameCapture* capture) {
    const gl::StateGuard guard;
    Impl& r = *impl_;
    r.gpuScene->uploadCamera(makeCameraUniforms(r.scene.camera, r.bounds, r.options.width, r.options.height));
    gl::PassTimer timer(gl::PassTimer::defaultMode());
    timer.begin("gbuffer");
    r.gbufferPass.run(*r.gpuScene, r.gbuffer);
    timer.end();
    const Impl::Baked baked = r.bakeAndTrace(timer);
    timer.begin("compose");
    r.composePass.run(*r.gpuScene, r.gbuffer, r.reflection, r.composed);
    timer.end();

    if (capture) {
        const GBufferData gbuffer = GBufferPass::read(r.gbuffer);
        capture->width = r.options.width;
        capture->height = r.options.height;
        capture->eye = r.scene.camera.position;
        capture->position = gbuffer.position;
        capture->normal = gbuffer.normal;
        capture->ids = gbuffer.ids;
        const std::size_t n = capture->position.size();
        capture->hit.resize(n);
        capture->reflection.resize(n);
        glGetTextureImage(r.reflection.hit.id(), 0, GL_RGBA, GL_FLOAT, GLsizei(n * sizeof(glm::vec4)), capture->hit.data());
        glGetTextureImage(r.reflection.color.id(), 0, GL_RGBA, GL_FLOAT, GLsizei(n * sizeof(glm::vec4)),
                          capture->reflection.data());
        capture->info.resize(n);
        glGetTextureImage(r.reflection.info.id(), 0, GL_RGBA_INTEGER, GL_UNSIGNED_INT, GLsizei(n * sizeof(glm::uvec4)),
                          capture->info.data());
        capture->countsFetches = r.method->countsFetches();
        capture->countsBytes = r.method->countsBytes();
    }
    if (stats) r.fillStats(*stats, baked, timer);
}

void Renderer::traceHostFrame(const HostFrame& frame, FrameStats* stats) {
    const gl::StateGuard guard;
    Impl& r = *impl_;
    CT_CHECK_AS(ErrorKind::Usage, finite(frame.view) && finite(frame.projection) && glm::determinant(frame.projection * frame.view) != 0.0f)
        << "HostFrame: view and projection must be finite and invertible";
    CT_CHECK_AS(ErrorKind::Usage, frame.normalSpace == HostFrame::NormalSpace::World || frame.normalSpace == HostFrame::NormalSpace::View)
        << "HostFrame::normalSpace: " << int(frame.normalSpace) << " is neither World nor View";
    CameraUniforms camera;
    camera.clipFromWorld = frame.projection * frame.view;
    camera.worldFromClip = glm::inverse(camera.clipFromWorld);
    camera.eye = glm::vec4(glm::vec3(glm::inverse(frame.view)[3]), 1.0f);
    camera.viewport = glm::vec4(float(r.options.width), float(r.options.height), 0.0f, 0.0f);
    r.gpuScene->uploadCamera(camera);
    if (!r.hostGBufferPass) r.hostGBufferPass.emplace(r.shaders);
    gl::PassTimer timer(gl::PassTimer::defaultMode());
    timer.begin("gbuffer");  // the host's, taken in
    r.hostGBufferPass->run(*r.gpuScene, frame, r.gbuffer);
    timer.end();
    const Impl::Baked baked = r.bakeAndTrace(timer);
    if (stats) r.fillStats(*stats, baked, timer);
}

unsigned Renderer::reflectionTexture() const { return impl_->reflection.color.id(); }

unsigned Renderer::reflectionInfoTexture() const { return impl_->reflection.info.id(); }

}  // namespace cubetrace
