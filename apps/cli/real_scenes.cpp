#include "real_scenes.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include <cubetrace/error.h>

namespace cubetrace::cli {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kPrefix = "real:";
constexpr const char* kInstallDir = "/usr/local/share/cubetrace-models";

std::string vec3Text(const glm::vec3& v) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%g,%g,%g", double(v.x), double(v.y), double(v.z));
    return buf;
}

}  // namespace

const std::vector<RealScene>& realScenes() {
    // Cameras chosen by looking at the frames (256x192, docs/bench.md "Real models").
    static const std::vector<RealScene> scenes = {
        {.name = "engine",
         .package = "assimp-testmodels",
         .path = "usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb",
         .mirror = "Material_20",
         .what = "CAD assembly (Khronos glTF sample 2CylinderEngine), its grey housing and fins chrome; the file's camera"},
        {.name = "lightcycle",
         .package = "gltron",
         .path = "usr/share/games/gltron/data/lightcycle-high.obj",
         .mirror = "Hull",
         .what = "game prop (GLtron's light cycle), its hull chrome over wheels and chassis",
         .cameraPos = glm::vec3(9.0f, -7.0f, 3.5f),
         .cameraTarget = glm::vec3(0.0f, 0.0f, -0.2f),
         .fov = 40.0f,
         .cameraUp = glm::vec3(0.0f, 0.0f, 1.0f)},
        {.name = "cornell",
         .package = "embree-tools",
         .path = "usr/share/doc/embree3/models/cornell_box.obj",
         .mirror = "tall_block",
         .what = "room (Embree's Cornell box, open at the front), its tall block chrome",
         .cameraPos = glm::vec3(500.0f, 250.0f, 40.0f),
         .cameraTarget = glm::vec3(370.0f, 165.0f, 350.0f),
         .fov = 60.0f},
    };
    return scenes;
}

const RealScene* findRealScene(std::string_view arg) {
    if (arg.substr(0, kPrefix.size()) != kPrefix) return nullptr;
    const std::string_view name = arg.substr(kPrefix.size());
    std::string names;
    for (const RealScene& s : realScenes()) {
        if (s.name == name) return &s;
        names += (names.empty() ? "" : ", ") + std::string(s.name);
    }
    throw Error(ErrorKind::Usage, std::string(arg) + ": no real scene of that name (real scenes: " + names +
                                      "; `real` runs them all in `cubetrace bench --scenes`)");
}

std::vector<std::string> expandRealScenes(const std::vector<std::string>& args) {
    std::vector<std::string> out;
    const auto add = [&](const std::string& item) {
        const bool real = item.rfind(kPrefix, 0) == 0;
        if (real && std::find(out.begin(), out.end(), item) != out.end()) return;
        out.push_back(item);
    };
    for (const std::string& a : args) {
        if (a == "real") {
            for (const RealScene& s : realScenes()) add(std::string(kPrefix) + std::string(s.name));
        } else {
            (void)findRealScene(a);  // throws for an unknown `real:` name, before any work
            add(a);
        }
    }
    return out;
}

fs::path realScenePath(const RealScene& scene) {
    std::vector<fs::path> candidates;
    if (const char* dir = std::getenv("CUBETRACE_MODELS"); dir && *dir)
        candidates.push_back(fs::path(dir) / scene.package / scene.path);
    candidates.push_back(fs::path(kInstallDir) / scene.package / scene.path);
    candidates.push_back(fs::path("/") / scene.path);
    std::error_code ec;
    for (const fs::path& p : candidates)
        if (fs::is_regular_file(p, ec)) return p;
    std::string looked;
    for (const fs::path& p : candidates) looked += "\n  " + p.string();
    throw Error(ErrorKind::Input, "real:" + std::string(scene.name) + ": the model of Debian package " +
                                      std::string(scene.package) +
                                      " is not installed; run scripts/install-models.sh (looked for:" + looked + ")");
}

Scene loadRealScene(const RealScene& real, const std::vector<std::string>& mirrors) {
    Scene scene = loadScene(realScenePath(real).string(),
                            {.mirrorNames = mirrors.empty() ? std::vector<std::string>{std::string(real.mirror)} : mirrors});
    if (real.cameraPos) scene.camera.position = *real.cameraPos;
    if (real.cameraTarget) scene.camera.target = *real.cameraTarget;
    if (real.cameraUp) scene.camera.up = *real.cameraUp;
    if (real.fov) scene.camera.fovYDegrees = *real.fov;
    scene.name = std::string(kPrefix) + std::string(real.name);
    validateScene(scene);
    return scene;
}

std::string describeRealScene(const RealScene& s) {
    std::string d = std::string(s.what) + "; file /" + std::string(s.path) + " (Debian package " +
                    std::string(s.package) + "), flags --mirror " + std::string(s.mirror);
    if (s.cameraPos) d += " --camera-pos " + vec3Text(*s.cameraPos);
    if (s.cameraTarget) d += " --camera-target " + vec3Text(*s.cameraTarget);
    if (s.fov) {
        char buf[32];
        std::snprintf(buf, sizeof buf, " --fov %g", double(*s.fov));
        d += buf;
    }
    if (s.cameraUp) d += ", camera up " + vec3Text(*s.cameraUp);
    return d;
}

Scene loadToolScene(const SceneArgs& args) {
    const RealScene* real = findRealScene(args.scene);
    if (!real) return args.load();
    Scene scene = loadRealScene(*real, args.mirrors);
    args.applyCamera(scene);
    validateScene(scene);
    return scene;
}

}  // namespace cubetrace::cli
