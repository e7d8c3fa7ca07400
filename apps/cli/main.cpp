// cubetrace: the command-line tool. Thin: parses flags, loads a scene, renders through the
// library, writes files and prints a summary. Exit codes: 0 ok, 1 internal error, 2 bad usage,
// 3 bad input, 4 no suitable OpenGL.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cubetrace/error.h>
#include <cubetrace/headless_context.h>
#include <cubetrace/image_io.h>
#include <cubetrace/renderer.h>
#include <cubetrace/scene.h>

#include "args.h"

namespace ct = cubetrace;
namespace fs = std::filesystem;

namespace {

/// Flags that pick and adjust a scene; shared by every subcommand that renders.
struct SceneArgs {
    std::string scene = "sphere-room";
    std::string cameraPos, cameraTarget;
    std::optional<float> fov;
    std::vector<std::string> mirrors;

    void add(CLI::App* app) {
        app->add_option("--scene", scene, "built-in scene name (see `cubetrace scenes`) or a .gltf/.glb/.obj file")
            ->capture_default_str();
        app->add_option("--camera-pos", cameraPos, "camera position x,y,z (world units)");
        app->add_option("--camera-target", cameraTarget, "point the camera looks at, x,y,z");
        app->add_option("--fov", fov, "vertical field of view in degrees");
        app->add_option("--mirror", mirrors, "make the mesh or material of this name a mirror (repeatable)");
    }

    ct::Scene load() const {
        ct::Scene s = ct::loadScene(scene, {.mirrorNames = mirrors});
        if (!cameraPos.empty()) s.camera.position = ct::cli::parseVec3(cameraPos, "--camera-pos");
        if (!cameraTarget.empty()) s.camera.target = ct::cli::parseVec3(cameraTarget, "--camera-target");
        if (fov) s.camera.fovYDegrees = *fov;
        ct::validateScene(s);
        return s;
    }
};

/// Flags of one rendered frame.
struct FrameArgs {
    std::string size = "512x512";
    int probeSize = 512;
    std::string method = std::string(ct::kDefaultMethod);
    std::string probes;
    std::string shaderDir;

    void add(CLI::App* app) {
        std::string methods;
        for (const ct::MethodInfo& m : ct::reflectionMethods()) methods += std::string(methods.empty() ? "" : ", ") + std::string(m.name);
        app->add_option("--method", method, "reflection method: " + methods)->capture_default_str();
        app->add_option("--size", size, "image size WIDTHxHEIGHT (1..8192 each)")->capture_default_str();
        app->add_option("--probe-size", probeSize, "probe face resolution in texels")->capture_default_str();
        app->add_option("--probes", probes, "probe centres x,y,z[;x,y,z...] (default: the scene's own, else each mirror's centre)");
        app->add_option("--shader-dir", shaderDir, "read shaders from this folder first (development; also CUBETRACE_SHADER_DIR)");
    }

    ct::RenderOptions options() const {
        ct::RenderOptions o;
        std::tie(o.width, o.height) = ct::cli::parseSize(size, "--size", 8192);
        o.probeSize = probeSize;
        o.method = method;
        if (!probes.empty()) o.probes = ct::cli::parseVec3List(probes, "--probes");
        if (!shaderDir.empty()) o.shaderDir = shaderDir;
        ct::validateRenderOptions(o);
        return o;
    }
};

nlohmann::json statsJson(const ct::Scene& scene, const ct::FrameStats& st) {
    nlohmann::json j;
    j["scene"] = scene.name;
    j["method"] = st.method;
    j["width"] = st.width;
    j["height"] = st.height;
    j["probe_size"] = st.probeSize;
    j["probes"] = nlohmann::json::array();
    for (const glm::vec3& p : st.probes) j["probes"].push_back({p.x, p.y, p.z});
    j["mirror_pixels"] = st.mirrorPixels;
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

void ensureParent(const fs::path& path) {
    if (path.has_parent_path()) {
        std::error_code ec;
        fs::create_directories(path.parent_path(), ec);  // a failure shows in checkWritable
    }
}

int runRender(const SceneArgs& sceneArgs, const FrameArgs& frameArgs, std::string out, std::string statsPath) {
    const ct::RenderOptions options = frameArgs.options();
    const auto start = std::chrono::steady_clock::now();
    const ct::Scene scene = sceneArgs.load();
    if (out.empty()) out = "out/" + scene.name + "-" + options.method + ".png";
    if (statsPath.empty()) statsPath = fs::path(out).replace_extension(".json").string();
    for (const std::string& p : {out, statsPath}) {
        ensureParent(p);
        ct::checkWritable(p);
    }

    ct::HeadlessContext context;
    ct::Renderer renderer(scene, options);
    ct::FrameStats stats;
    const ct::Image image = renderer.render(&stats);
    ct::writePng(out, image);
    const nlohmann::json j = statsJson(scene, stats);
    ct::writeFileAtomic(statsPath, j.dump(2) + "\n");
    const double wall = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

    std::printf("cubetrace %s — %s\n", CUBETRACE_VERSION, stats.glRenderer.c_str());
    std::printf("  scene     %s: %zu meshes, %zu triangles, %zu mirror(s)\n", scene.name.c_str(), scene.meshes.size(),
                scene.triangleCount(), scene.mirrorCount());
    std::printf("  method    %s, %dx%d", stats.method.c_str(), stats.width, stats.height);
    if (stats.probeSize) std::printf(", %zu probe(s) of %d²", stats.probes.size(), stats.probeSize);
    std::printf("\n  mirror    %zu pixels (%.1f %% of the image)\n", stats.mirrorPixels,
                100.0 * double(stats.mirrorPixels) / double(stats.width * stats.height));
    std::printf("  time      ");
    for (const auto& [name, ms] : stats.timeMs) std::printf("%s %.1f ms  ", name.c_str(), ms);
    std::printf("(%s; wall %.0f ms incl. setup)\n", stats.timing.c_str(), wall);
    std::printf("  wrote     %s, %s\n", out.c_str(), statsPath.c_str());
    return 0;
}

int runScenes() {
    for (const ct::BuiltinSceneInfo& s : ct::builtinScenes())
        std::printf("%-12s %.*s\n", std::string(s.name).c_str(), int(s.description.size()), s.description.data());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"cubetrace: accurate mirror reflections on curved surfaces by cubemap tracing"};
    app.set_version_flag("--version", std::string("cubetrace ") + CUBETRACE_VERSION);
    app.require_subcommand(1);

    SceneArgs sceneArgs;
    FrameArgs frameArgs;
    std::string out, statsPath;
    CLI::App* render = app.add_subcommand("render", "render a scene to a PNG and a stats JSON");
    sceneArgs.add(render);
    frameArgs.add(render);
    render->add_option("--out", out, "output PNG (default out/<scene>-<method>.png)");
    render->add_option("--stats", statsPath, "stats JSON (default: the PNG's path with .json)");

    CLI::App* scenes = app.add_subcommand("scenes", "list the built-in scenes");
    CLI::App* methods = app.add_subcommand("methods", "list the reflection methods");

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : int(ct::ErrorKind::Usage);
    }

    try {
        if (render->parsed()) return runRender(sceneArgs, frameArgs, out, statsPath);
        if (scenes->parsed()) return runScenes();
        if (methods->parsed()) {
            for (const ct::MethodInfo& m : ct::reflectionMethods())
                std::printf("%-16s %.*s\n", std::string(m.name).c_str(), int(m.description.size()), m.description.data());
            return 0;
        }
    } catch (const ct::Error& e) {
        std::fprintf(stderr, "cubetrace: error: %s\n", e.what());
        return e.exitCode();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "cubetrace: internal error: %s\n", e.what());
        return int(ct::ErrorKind::Internal);
    }
    return 0;
}
