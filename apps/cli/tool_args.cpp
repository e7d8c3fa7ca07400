#include "tool_args.h"

#include <cmath>
#include <cstdio>

#include <cubetrace/error.h>

#include "args.h"

namespace cubetrace::cli {

void SceneArgs::add(CLI::App* app, bool eyeNames) {
    app->add_option("--scene", scene,
                    "built-in scene name (see `cubetrace scenes`), a .gltf/.glb/.obj file, or real:NAME (the bench's real models: "
                    "scripts/install-models.sh; their mirror and view unless --mirror or camera flags say otherwise)")
        ->capture_default_str();
    if (eyeNames) {
        app->add_option("--eye", cameraPos, "the eye point x,y,z (world units; default: the scene camera's position)");
        app->add_option("--look", cameraTarget, "the point the eye looks at, x,y,z (default: the scene camera's target)");
    } else {
        app->add_option("--camera-pos", cameraPos, "camera position x,y,z (world units)");
        app->add_option("--camera-target", cameraTarget, "point the camera looks at, x,y,z");
    }
    app->add_option("--camera-up", cameraUp, "the camera's up direction x,y,z (default: the scene's, else +Y)");
    app->add_option("--fov", fov, "vertical field of view in degrees");
    app->add_option("--mirror", mirrors, "make the mesh (by its name, the name its parts name#0, name#1 share, or its glTF node's) or material of this name a mirror (repeatable)");
}

Scene SceneArgs::load() const {
    Scene s = loadScene(scene, {.mirrorNames = mirrors});
    applyCamera(s);
    validateScene(s);
    return s;
}

void SceneArgs::applyCamera(Scene& s) const {
    if (!cameraPos.empty()) s.camera.position = parseVec3(cameraPos, "--camera-pos");
    if (!cameraTarget.empty()) s.camera.target = parseVec3(cameraTarget, "--camera-target");
    if (!cameraUp.empty()) {
        s.camera.up = parseVec3(cameraUp, "--camera-up");
        CT_CHECK_AS(ErrorKind::Usage, glm::length(s.camera.up) > 0.0f) << "--camera-up " << cameraUp << ": the up direction must not be zero";
    }
    if (fov) s.camera.fovYDegrees = *fov;
}

void FrameArgs::add(CLI::App* app) {
    std::string methods;
    for (const MethodInfo& m : reflectionMethods()) methods += std::string(methods.empty() ? "" : ", ") + std::string(m.name);
    app->add_option("--method", method, "reflection method: " + methods)->capture_default_str();
    app->add_option("--size", size, "image size WIDTHxHEIGHT (1..8192 each)")->capture_default_str();
    app->add_option("--probe-size", probeSize, "probe face resolution in texels")->capture_default_str();
    app->add_option("--bounces", bounces, "reflections a path may have, the first mirror's included (1..8)")
        ->capture_default_str();
    app->add_option("--self", self, "cubemap tracing: reflector hits traced exactly (exact) or from mirror texels in the probes (probe)")
        ->capture_default_str();
    app->add_option("--unresolved", unresolved, "cubemap tracing: rays no probe can decide: exact (BVH), envmap or flag (magenta)")
        ->capture_default_str();
    app->add_option("--path", path, "cubemap tracing: fragment pass or compute dispatch over compacted rays")
        ->capture_default_str();
    app->add_option("--steps", steps, "cubetrace-linear: fixed steps along each ray")->capture_default_str();
    app->add_option("--layers", layers, "cubemap tracing: depth layers per probe texel (1.." + std::to_string(kMaxProbeLayers) +
                                            "; 1 = a plain distance cube map)")
        ->capture_default_str();
    app->add_option("--probes", probes, "probe centres x,y,z[;x,y,z...] (default: see --placement)");
    app->add_option("--placement", placement,
                    "where probes go without --probes: scene (the scene's own probes - glTF probe* nodes - else "
                    "automatic), auto (automatic even when the scene has probes), view (automatic, scored by the reflections "
                    "the scene camera sees when the probes are placed)")
        ->capture_default_str();
    app->add_option("--probe-budget", probeBudget,
                    "automatic placement: probes for the whole scene (1.." + std::to_string(kMaxProbeBudget) + ")")
        ->capture_default_str();
    app->add_option("--shader-dir", shaderDir, "read shaders from this folder first (development; also CUBETRACE_SHADER_DIR)");
}

RenderOptions FrameArgs::options() const {
    RenderOptions o;
    std::tie(o.width, o.height) = parseSize(size, "--size", 8192);
    o.probeSize = probeSize;
    o.method = method;
    o.bounces = bounces;
    o.self = self;
    o.unresolved = unresolved;
    o.path = path;
    o.steps = steps;
    o.probeBudget = probeBudget;
    o.layers = layers;
    o.placement = placement;
    if (!probes.empty()) o.probes = parseVec3List(probes, "--probes");
    if (!shaderDir.empty()) o.shaderDir = shaderDir;
    validateRenderOptions(o);
    return o;
}

void warnOfProbesOutside(const Scene& scene, const RenderOptions& options) {
    const Bounds b = scene.worldBounds();
    for (const glm::vec3& p : options.probes)
        if (!b.contains(p))
            std::fprintf(stderr,
                         "cubetrace: warning: probe %g,%g,%g lies outside the scene's bounds: it sees the scene from outside, and may "
                         "answer rays inside it wrongly (a sky where a closed room's wall is)\n",
                         double(p.x), double(p.y), double(p.z));
}

nlohmann::json statsJson(const Scene& scene, const FrameStats& st) {
    auto vec3 = [](const glm::vec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); };
    nlohmann::json j;
    j["scene"] = scene.name;
    j["camera"] = {{"position", vec3(scene.camera.position)},
                   {"target", vec3(scene.camera.target)},
                   {"up", vec3(scene.camera.imageUp())},  // the one the image was made with
                   {"fov_y_degrees", scene.camera.fovYDegrees}};
    j["method"] = st.method;
    j["width"] = st.width;
    j["height"] = st.height;
    j["probe_size"] = st.probeSize;
    j["layers"] = st.layers;
    j["probe_bytes"] = st.probeBytes;
    j["probes"] = nlohmann::json::array();
    for (const glm::vec3& p : st.probes) j["probes"].push_back(vec3(p));
    j["probes_baked"] = st.probesBaked;
    j["faces_baked"] = st.facesBaked;
    j["mirror_pixels"] = st.mirrorPixels;
    const RayCounts& r = st.rays;
    j["rays"] = {{"hit", r.hit},
                 {"sky", r.sky},
                 {"unresolved", r.unresolved},
                 {"fallback", r.fallback},
                 {"unresolved_share", r.share(r.unresolved)},
                 // Methods without probes (exact, planar, parallax's box) have no probe answers: null.
                 {"probe_answered", st.probeSize > 0 ? nlohmann::json(r.probeAnswered()) : nlohmann::json(nullptr)},
                 {"probe_share", st.probeSize > 0 ? nlohmann::json(r.share(r.probeAnswered())) : nlohmann::json(nullptr)},
                 {"fallback_share", st.probeSize > 0 ? nlohmann::json(r.share(r.fallback)) : nlohmann::json(nullptr)},
                 {"layer_hits", r.layerHits},
                 {"unknown_reasons", unknownReasonsJson(r.unknownReasons)},
                 {"fetches_mean", st.countsFetches ? nlohmann::json(r.mirror ? double(r.fetches) / double(r.mirror) : 0.0) : nlohmann::json(nullptr)},
                 {"fetches_max", st.countsFetches ? nlohmann::json(r.fetchesMax) : nlohmann::json(nullptr)},
                 {"bytes_per_ray", optionalNumber(r.bytesPerRay())}};
    j["triangles"] = scene.triangleCount();
    nlohmann::json t = nlohmann::json::object();
    double total = 0.0;
    for (const auto& [name, ms] : st.timeMs) {
        t[name] = ms;
        total += ms;
    }
    t["total"] = total;
    j["time_ms"] = t;
    j["timing"] = st.timing;
    j["gl_renderer"] = st.glRenderer;
    j["version"] = CUBETRACE_VERSION;
    return j;
}

int runTool(std::string_view tool, CLI::App& app, int argc, char** argv, const std::function<int()>& body) {
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : int(ErrorKind::Usage);
    }
    const std::string name(tool);
    try {
        return body();
    } catch (const Error& e) {
        std::fprintf(stderr, "%s: error: %s\n", name.c_str(), e.what());
        return e.exitCode();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: internal error: %s\n", name.c_str(), e.what());
        return int(ErrorKind::Internal);
    }
}

nlohmann::json numberOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json optionalNumber(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

nlohmann::json unknownReasonsJson(const std::array<std::uint64_t, kUnknownReasons>& counts) {
    nlohmann::json j = nlohmann::json::object();
    for (int k = 1; k < kUnknownReasons; ++k)
        if (counts[std::size_t(k)] != 0) j[std::string(unknownReasonName(UnknownReason(k)))] = counts[std::size_t(k)];
    return j;
}

nlohmann::json metricsJson(const Scene& scene, const CompareResult& r, int bounces) {
    nlohmann::json j = statsJson(scene, r.stats);
    j["bounces"] = bounces;
    j["mirror_pixels"] = r.mirrorPixels;
    j["hit_accuracy"] = r.hitAccuracy;
    j["hit_accuracy_strict"] = r.hitAccuracyStrict;
    j["false_hits"] = r.falseHits;
    j["missed_hits"] = r.missedHits;
    j["unresolved"] = r.unresolved;
    j["mae"] = r.mae;
    j["psnr_db"] = numberOrNull(r.psnrDb);  // null: identical mirror pixels (infinite PSNR)
    j["ssim"] = r.ssim;
    j["reference_ms"] = r.referenceMs;
    j["reference_rays_per_second"] = r.referenceRaysPerSecond;
    j["fetches_mean"] = optionalNumber(r.fetchesMean);
    j["fetches_median"] = optionalNumber(r.fetchesMedian);
    j["fetches_p99"] = optionalNumber(r.fetchesP99);
    j["bytes_per_ray"] = optionalNumber(r.bytesPerRay);
    return j;
}

}  // namespace cubetrace::cli
