// One frame, in order: G-buffer, probe bake, the chosen reflection method, compose.
#include <cubetrace/renderer.h>

#include <cubetrace/error.h>
#include <cubetrace/headless_context.h>

#include "gl/timer.h"
#include "methods/method.h"
#include "passes/compose.h"
#include "passes/gbuffer.h"
#include "passes/gpu_scene.h"
#include "passes/probe_hierarchy.h"
#include "passes/probes.h"
#include "probe_placement.h"

namespace cubetrace {

namespace {
constexpr int kMaxImageSize = 8192;
constexpr int kMaxProbeSize = 4096;
}  // namespace

void validateRenderOptions(const RenderOptions& o) {
    CT_CHECK_AS(ErrorKind::Usage, o.width >= 1 && o.width <= kMaxImageSize && o.height >= 1 && o.height <= kMaxImageSize)
        << "--size " << o.width << "x" << o.height << ": each side must be 1.." << kMaxImageSize;
    CT_CHECK_AS(ErrorKind::Usage, o.probeSize >= 1 && o.probeSize <= kMaxProbeSize)
        << "--probe-size " << o.probeSize << ": must be 1.." << kMaxProbeSize;
    CT_CHECK_AS(ErrorKind::Usage, o.bounces >= 1 && o.bounces <= 8) << "--bounces " << o.bounces << ": must be 1..8";
    CT_CHECK_AS(ErrorKind::Usage, o.self == "exact" || o.self == "probe") << "--self " << o.self << ": must be exact or probe";
    CT_CHECK_AS(ErrorKind::Usage, o.unresolved == "exact" || o.unresolved == "envmap" || o.unresolved == "flag")
        << "--unresolved " << o.unresolved << ": must be exact, envmap or flag";
    CT_CHECK_AS(ErrorKind::Usage, o.path == "fragment" || o.path == "compute") << "--path " << o.path << ": must be fragment or compute";
    CT_CHECK_AS(ErrorKind::Usage, o.probeCount >= 1 && o.probeCount <= 16) << "--probe-count " << o.probeCount << ": must be 1..16";
    CT_CHECK_AS(ErrorKind::Usage, o.steps >= 2 && o.steps <= 65536) << "--steps " << o.steps << ": must be 2..65536";
    bool known = false;
    for (const MethodInfo& m : reflectionMethods()) known |= m.name == o.method;
    if (!known) {
        std::string valid;
        for (const MethodInfo& m : reflectionMethods()) valid += std::string(valid.empty() ? "" : ", ") + std::string(m.name);
        throw Error(ErrorKind::Usage, "--method " + o.method + ": unknown method (valid: " + valid + ")");
    }
}

struct Renderer::Impl {
    const Scene& scene;
    RenderOptions options;
    gl::ShaderSources shaders;
    GBufferPass gbufferPass;
    ProbeBakePass bakePass;
    ProbeHierarchyPass hierarchyPass;
    ComposePass composePass;
    GBuffer gbuffer;
    ReflectionTarget reflection;
    ComposeTarget composed;
    // What depends on the scene's content, rebuilt by setUpScene().
    std::unique_ptr<GpuScene> gpuScene;
    std::unique_ptr<ReflectionMethod> method;
    std::optional<ProbeSet> probes;

    Impl(const Scene& s, const RenderOptions& o)
        : scene(s),
          options(o),
          shaders(o.shaderDir),
          gbufferPass(shaders),
          bakePass(shaders),
          hierarchyPass(shaders),
          composePass(shaders),
          gbuffer(gbufferPass.makeTarget(o.width, o.height)),
          reflection(makeReflectionTarget(o.width, o.height)),
          composed(composePass.makeTarget(o.width, o.height)) {
        // Filter across cube faces instead of clamping at each face's edge.
        glEnable(GL_TEXTURE_CUBE_MAP_SEAMLESS);
        setUpScene();
    }

    void setUpScene() {
        validateScene(scene);
        probes.reset();  // drop the old scene's GPU data before building the new one's
        gpuScene.reset();
        gpuScene = std::make_unique<GpuScene>(scene);
        if (!method)
            method = makeReflectionMethod(options.method, shaders, scene, options);
        else
            method->prepare(scene);  // programs stay compiled
        // A scene without mirrors has no reflection to compute: no probes, no trace.
        if (method->usesProbes() && scene.mirrorCount() > 0) {
            const std::vector<glm::vec3> centers =
                options.probes.empty() ? placeProbes(scene, {.probesPerMirror = options.probeCount}) : options.probes;
            probes = bakePass.makeTarget(scene, makeProbes(scene, centers, method->probesExcludeMirrors()), options.probeSize);
        }
    }
};

Renderer::Renderer(const Scene& scene, const RenderOptions& options) {
    validateRenderOptions(options);
    impl_ = std::make_unique<Impl>(scene, options);
}

void Renderer::sceneChanged() { impl_->setUpScene(); }

Renderer::~Renderer() = default;

Image Renderer::render(FrameStats* stats, FrameCapture* capture) {
    Impl& r = *impl_;
    r.gpuScene->uploadCamera(makeCameraUniforms(r.scene.camera, r.scene.worldBounds(), r.options.width, r.options.height));
    gl::PassTimer timer(gl::PassTimer::defaultMode());
    timer.begin("gbuffer");
    r.gbufferPass.run(*r.gpuScene, r.gbuffer);
    timer.end();
    if (r.probes) {
        timer.begin("bake");
        r.bakePass.run(*r.gpuScene, *r.probes);
        timer.end();
        if (r.method->usesHierarchy()) {
            timer.begin("hierarchy");
            r.hierarchyPass.run(*r.probes);
            timer.end();
        }
    }
    timer.begin("reflection");
    const float zero[4] = {0, 0, 0, 0};
    glClearNamedFramebufferfv(r.reflection.framebuffer.id(), GL_COLOR, 0, zero);
    glClearNamedFramebufferfv(r.reflection.framebuffer.id(), GL_COLOR, 1, zero);
    const GLuint zeroInfo[4] = {0, 0, 0, 0};
    glClearNamedFramebufferuiv(r.reflection.framebuffer.id(), GL_COLOR, 2, zeroInfo);
    if (r.scene.mirrorCount() > 0) r.method->trace({*r.gpuScene, r.gbuffer, r.probes ? &*r.probes : nullptr}, r.reflection);
    timer.end();
    timer.begin("compose");
    r.composePass.run(*r.gpuScene, r.gbuffer, r.reflection, r.composed);
    timer.end();

    Image image{r.options.width, r.options.height, ComposePass::readTopDown(r.composed)};
    std::optional<GBufferData> gbuffer;
    if (stats || capture) gbuffer = GBufferPass::read(r.gbuffer);
    if (capture) {
        capture->width = r.options.width;
        capture->height = r.options.height;
        capture->eye = r.scene.camera.position;
        capture->position = gbuffer->position;
        capture->normal = gbuffer->normal;
        capture->ids = gbuffer->ids;
        const std::size_t n = capture->position.size();
        capture->hit.resize(n);
        capture->reflection.resize(n);
        glGetTextureImage(r.reflection.hit.id(), 0, GL_RGBA, GL_FLOAT, GLsizei(n * sizeof(glm::vec4)), capture->hit.data());
        glGetTextureImage(r.reflection.color.id(), 0, GL_RGBA, GL_FLOAT, GLsizei(n * sizeof(glm::vec4)),
                          capture->reflection.data());
        capture->info.resize(n);
        glGetTextureImage(r.reflection.info.id(), 0, GL_RG_INTEGER, GL_UNSIGNED_INT, GLsizei(n * sizeof(glm::uvec2)),
                          capture->info.data());
        capture->countsFetches = r.method->countsFetches();
    }
    if (stats) {
        stats->method = r.options.method;
        stats->width = r.options.width;
        stats->height = r.options.height;
        stats->probeSize = r.probes ? r.options.probeSize : 0;
        stats->probes.clear();
        if (r.probes)
            for (const Probe& p : r.probes->probes) stats->probes.push_back(p.center);
        stats->mirrorPixels = gbuffer->mirrorPixels();
        stats->timeMs = timer.results();
        stats->timing = timer.modeName();
        stats->glRenderer = glRenderer();
    }
    return image;
}

}  // namespace cubetrace
