#include "glare.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>

#include <cubetrace/error.h>
#include <cubetrace/glare.h>
#include <cubetrace/headless_context.h>
#include <cubetrace/image_io.h>
#include <cubetrace/renderer.h>

#include "args.h"
#include "glare_report.h"
#include "progress.h"
#include "real_scenes.h"

namespace cubetrace::cli {

namespace fs = std::filesystem;

namespace {

using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr const char* kDefaultSweep = "0:360:10,0:90:5";

double msSince(Clock::time_point start) { return std::chrono::duration<double, std::milli>(Clock::now() - start).count(); }

Json vec3Json(glm::vec3 v) { return Json::array({v.x, v.y, v.z}); }

// The eye's frame: where it looks, its right and its up.
struct EyeFrame {
    glm::vec3 forward, right, up;
    explicit EyeFrame(const Camera& c) {
        forward = glm::normalize(c.target - c.position);
        right = glm::cross(forward, glm::normalize(c.up));
        right = glm::length(right) > 1e-4f ? glm::normalize(right) : glm::vec3(1.0f, 0.0f, 0.0f);
        up = glm::cross(right, forward);
    }
};

Json sourceJson(const GlareSource& s, const EyeFrame& eye) {
    Json j;
    j["illuminance_lx"] = s.illuminanceLx;
    j["pixels"] = s.pixels;
    if (s.illuminanceLx > 0.0) {
        const glm::vec3 d = s.direction;
        const float f = glm::dot(d, eye.forward), r = glm::dot(d, eye.right), u = glm::dot(d, eye.up);
        j["direction"] = vec3Json(d);
        // Angles in the eye's view: right of and above the line of sight, and off it (what
        // disability-glare formulas take).
        j["view_angles_deg"] = {{"right", glm::degrees(std::atan2(r, f))},
                                {"up", glm::degrees(std::atan2(u, std::hypot(f, r)))},
                                {"off_axis", glm::degrees(std::acos(std::clamp(f, -1.0f, 1.0f)))}};
        j["pixel"] = Json::array({s.pixel.x, s.pixel.y});
    } else {
        j["direction"] = nullptr;
        j["view_angles_deg"] = nullptr;
        j["pixel"] = nullptr;
    }
    return j;
}

Json resultJson(const GlareResult& r, const Scene& scene, const EyeFrame& eye) {
    Json j = sourceJson(r, eye);
    j["solid_angle_sr"] = r.solidAngleSr;
    j["brightest_pixel_lx"] = r.brightestPixelLx;
    Json mirrors = Json::object();
    for (const auto& [mesh, source] : r.byMirror) mirrors[scene.meshes.at(mesh).name] = sourceJson(source, eye);
    j["mirrors"] = mirrors;
    Json bounces = Json::object();
    for (const auto& [n, lux] : r.byBounces) bounces[std::to_string(n)] = lux;
    j["bounces"] = bounces;
    return j;
}

struct Worst {
    double lux = 0.0;
    int eye = -1, sun = -1;
    Json json(const std::vector<SunAngles>& suns, const std::vector<glm::vec3>& eyes) const {
        if (sun < 0) return {{"azimuth", nullptr}, {"elevation", nullptr}, {"eye", nullptr}, {"illuminance_lx", 0.0}};
        return {{"azimuth", suns[std::size_t(sun)].azimuth},
                {"elevation", suns[std::size_t(sun)].elevation},
                {"eye", vec3Json(eyes[std::size_t(eye)])},
                {"illuminance_lx", lux}};
    }
    void offer(double l, int e, int s) {
        if (l > lux) *this = {l, e, s};
    }
};

std::string number(double v, const char* format = "%g") {
    char buf[64];
    std::snprintf(buf, sizeof buf, format, v);
    return buf;
}

/// The methods glare takes, "a, b, c": those that trace each path to where it leaves the scene.
std::string exitRecordingMethods() {
    std::string names;
    for (const MethodInfo& m : reflectionMethods())
        if (m.recordsExits) names += std::string(names.empty() ? "" : ", ") + std::string(m.name);
    return names;
}

}  // namespace

GlareCommand::GlareCommand(CLI::App& app) {
    command_ = app.add_subcommand("glare",
                                  "can a mirror blind the eye? Traces the eye's view once and finds, for every sun position, the "
                                  "mirror pixels that show the sun and the illuminance at the eye (docs/glare.md)");
    scene_.scene = "trim";
    scene_.add(command_, true);
    frame_.size = "640x480";
    frame_.add(command_);
    command_->get_option("--method")->description("reflection method: " + exitRecordingMethods());  // run() refuses the others
    command_->add_option("--eyes", eyesFile_, "a file of eye points, one x,y,z per line (an eye box): each is traced, all look at --look");
    command_->add_option("--sun", sun_, "one sun position: azimuth,elevation in degrees (azimuth from +Z toward +X, elevation above the horizon)");
    command_->add_option("--sun-sweep", sweep_,
                         std::string("sun positions az0:az1:step,el0:el1:step, degrees (default without --sun: ") + kDefaultSweep +
                             ", the sky hemisphere)");
    command_->add_option("--sun-lux", sunLux_, "the sun's illuminance at normal incidence, lx")->capture_default_str();
    command_->add_option("--sun-diameter", sunDiameter_, "the sun's apparent diameter, degrees")->capture_default_str();
    command_->add_flag("--reference", reference_, "also compute every figure from the exact Embree reference on the same pixels");
    command_->add_option("--out-dir", outDir_, "folder for glare.png, glare.json and, for a sweep, glare_map.svg and glare.csv")
        ->capture_default_str();
}

int GlareCommand::run() const {
    const RenderOptions options = frame_.options();
    if (!methodRecordsExits(options.method))
        throw Error(ErrorKind::Usage, "--method " + options.method +
                                          ": glare needs a method that traces each path to where it leaves the scene: " + exitRecordingMethods());
    CT_CHECK_AS(ErrorKind::Usage, sun_.empty() || sweep_.empty()) << "give --sun or --sun-sweep, not both";
    CT_CHECK_AS(ErrorKind::Usage, eyesFile_.empty() || scene_.cameraPos.empty()) << "give --eye or --eyes, not both";
    CT_CHECK_AS(ErrorKind::Usage, std::isfinite(sunLux_) && sunLux_ > 0.0) << "--sun-lux " << sunLux_ << ": must be > 0";
    CT_CHECK_AS(ErrorKind::Usage, sunDiameter_ >= kMinSunDiameterDegrees && sunDiameter_ < 90.0)
        << "--sun-diameter " << sunDiameter_ << ": must be in [" << kMinSunDiameterDegrees << ", 90) degrees (a smaller source: a lamp)";
    const bool sweep = sun_.empty();
    const std::vector<SunAngles> suns =
        sweep ? parseSunSweep(sweep_.empty() ? kDefaultSweep : sweep_, "--sun-sweep") : std::vector{parseSunAngles(sun_, "--sun")};

    Scene scene = loadToolScene(scene_);
    const std::vector<glm::vec3> eyes = eyesFile_.empty() ? std::vector{scene.camera.position} : readPointsFile(eyesFile_, "--eyes");
    const glm::vec3 look = scene.camera.target;
    for (const glm::vec3& eye : eyes)
        CT_CHECK_AS(ErrorKind::Usage, glm::length(look - eye) > 1e-6f) << "an eye at the point it looks at (--look)";

    const fs::path dir(outDir_);
    std::error_code ec;
    fs::create_directories(dir, ec);  // a failure shows in checkWritable
    std::vector<std::string> files = {"glare.png", "glare.json"};
    if (sweep) files.insert(files.end(), {"glare_map.svg", "glare.csv"});
    for (const std::string& f : files) checkWritable(dir / f);

    HeadlessContext context;
    Renderer renderer(scene, options);
    Progress progress(eyes.size() * (1 + suns.size()));
    const auto start = Clock::now();

    // results[eye][sun], lampResults[eye][lamp]
    std::vector<std::vector<GlareResult>> results(eyes.size()), referenceResults(eyes.size());
    std::vector<std::vector<GlareResult>> lampResults(eyes.size()), referenceLampResults(eyes.size());
    Worst worst, referenceWorst;
    std::optional<GlareView> worstView;
    Image worstImage;
    Json eyesJson = Json::array();
    double traceMs = 0.0, referenceMs = 0.0, evaluateMs = 0.0;
    for (std::size_t k = 0; k < eyes.size(); ++k) {
        const std::string which = eyes.size() > 1 ? "eye " + std::to_string(k + 1) + "/" + std::to_string(eyes.size()) + " · " : "";
        progress.status(which + "trace");
        scene.camera.position = eyes[k];
        scene.camera.target = look;
        auto t0 = Clock::now();
        FrameStats stats;
        FrameCapture capture;
        Image image = renderer.render(&stats, &capture);
        GlareView view = glareView(scene, scene.camera, capture);
        const double frameMs = msSince(t0);
        traceMs += frameMs;
        std::optional<GlareView> reference;
        double eyeReferenceMs = 0.0;
        if (reference_) {
            progress.status(which + "reference");
            t0 = Clock::now();
            reference = glareView(scene, scene.camera, capture, {.reference = true, .bounces = options.bounces});
            eyeReferenceMs = msSince(t0);
            referenceMs += eyeReferenceMs;
        }
        progress.frameDone();
        Json e = {{"eye", vec3Json(eyes[k])},
                  {"mirror_pixels", view.exits.size()},
                  {"leave_the_scene", view.sky},
                  {"blocked", view.blocked},
                  {"unresolved", view.unresolved},
                  {"thin", view.thin},
                  {"trace_ms", frameMs}};
        if (reference) e["reference"] = {{"leave_the_scene", reference->sky}, {"blocked", reference->blocked}, {"trace_ms", eyeReferenceMs}};
        eyesJson.push_back(e);

        t0 = Clock::now();
        const double worstBefore = worst.lux;
        // One pass over the exits per sun position, the positions shared out over the cores
        // (evaluateGlare only reads the view).
        results[k].resize(suns.size());
        if (reference) referenceResults[k].resize(suns.size());
        std::atomic<std::size_t> next{0};
        auto worker = [&](bool reports) {
            for (std::size_t i; (i = next.fetch_add(1)) < suns.size();) {
                if (reports && i % 32 == 0) progress.status(which + "sun " + std::to_string(i + 1) + "/" + std::to_string(suns.size()));
                const Sun sun{.direction = sunDirection(suns[i].azimuth, suns[i].elevation),
                              .illuminanceLx = sunLux_,
                              .diameterDegrees = sunDiameter_};
                results[k][i] = evaluateGlare(view, sun);
                if (reference) referenceResults[k][i] = evaluateGlare(*reference, sun);
            }
        };
        {
            std::vector<std::jthread> pool;
            for (unsigned t = 1; t < std::max(1u, std::thread::hardware_concurrency()); ++t) pool.emplace_back(worker, false);
            worker(true);  // this thread alone draws the progress bar
        }
        for (std::size_t i = 0; i < suns.size(); ++i) {
            worst.offer(results[k][i].illuminanceLx, int(k), int(i));
            if (reference) referenceWorst.offer(referenceResults[k][i].illuminanceLx, int(k), int(i));
            progress.frameDone();
        }
        // The scene file's lamps, seen straight in the first mirror: independent of the sun.
        for (const PunctualLight& lamp : scene.lamps) {
            lampResults[k].push_back(evaluateLampGlare(view, lamp));
            if (reference) referenceLampResults[k].push_back(evaluateLampGlare(*reference, lamp));
        }
        evaluateMs += msSince(t0);
        if (worst.lux > worstBefore || !worstView) {
            worstView = std::move(view);
            worstImage = std::move(image);
        }
    }
    progress.finish();

    // glare.png: the worst case's view (the first eye's when nothing glares).
    const int wi = std::max(0, worst.sun);
    const SunAngles& ws = suns[std::size_t(wi)];
    std::vector<float> pixelLux;
    const GlareResult worstResult =
        evaluateGlare(*worstView, {.direction = sunDirection(ws.azimuth, ws.elevation), .illuminanceLx = sunLux_, .diameterDegrees = sunDiameter_},
                      &pixelLux);
    std::string title;
    if (worst.sun < 0)
        title = sweep ? "no glare from any of " + std::to_string(suns.size()) + " sun positions" : "no glare from this sun";
    else
        title = "sun azimuth " + number(ws.azimuth) + ", elevation " + number(ws.elevation) + ": " +
                number(worst.lux, worst.lux >= 100 ? "%.0f" : "%.3g") + " lx at the eye" +
                (sweep ? " (the worst of " + std::to_string(suns.size()) + " positions)" : "");
    writePng(dir / "glare.png", glareImage(worstImage, pixelLux, worstResult, scene, title));

    Json j;
    j["scene"] = scene.name;
    j["method"] = options.method;
    j["width"] = options.width;
    j["height"] = options.height;
    j["look"] = vec3Json(look);
    j["fov_y_degrees"] = scene.camera.fovYDegrees;
    j["sun"] = {{"illuminance_lx", sunLux_}, {"diameter_degrees", sunDiameter_}};
    j["worst"] = worst.json(suns, eyes);
    if (reference_) {
        j["reference_worst"] = referenceWorst.json(suns, eyes);
        j["worst_difference"] = referenceWorst.lux > 0.0 ? (worst.lux - referenceWorst.lux) / referenceWorst.lux : 0.0;
    }
    j["eyes"] = eyesJson;
    // Per eye, entry i of a table of results, and with --reference the reference's beside it.
    using Table = std::vector<std::vector<GlareResult>>;  // [eye][sun or lamp]
    auto perEye = [&](const Table& method, const Table& ref, std::size_t i) {
        Json out = Json::array();
        for (std::size_t k = 0; k < eyes.size(); ++k) {
            Camera camera = scene.camera;
            camera.position = eyes[k];
            const EyeFrame frame(camera);
            Json r = resultJson(method[k][i], scene, frame);
            r["eye"] = vec3Json(eyes[k]);
            if (reference_) r["reference"] = resultJson(ref[k][i], scene, frame);
            out.push_back(r);
        }
        return out;
    };
    Json sunsJson = Json::array();
    for (std::size_t i = 0; i < suns.size(); ++i) {
        sunsJson.push_back({{"azimuth", suns[i].azimuth},
                            {"elevation", suns[i].elevation},
                            {"direction", vec3Json(sunDirection(suns[i].azimuth, suns[i].elevation))},
                            {"eyes", perEye(results, referenceResults, i)}});
    }
    j["suns"] = sunsJson;
    Json lampsJson = Json::array();
    for (std::size_t l = 0; l < scene.lamps.size(); ++l) {
        const PunctualLight& lamp = scene.lamps[l];
        lampsJson.push_back({{"name", lamp.name},
                             {"type", lamp.spot ? "spot" : "point"},
                             {"position", vec3Json(lamp.position)},
                             {"intensity_cd", lamp.intensity},
                             {"eyes", perEye(lampResults, referenceLampResults, l)}});
    }
    j["lamps"] = lampsJson;
    const double totalMs = msSince(start);
    j["time_ms"] = {{"trace", traceMs}, {"reference", referenceMs}, {"evaluate", evaluateMs}, {"total", totalMs}};
    j["version"] = CUBETRACE_VERSION;
    writeFileAtomic(dir / "glare.json", j.dump(2) + "\n");

    if (sweep) {
        std::vector<GlareCell> cells;
        std::string csv = "azimuth,elevation,eye,eye_x,eye_y,eye_z,illuminance_lx,pixels,solid_angle_sr";
        if (reference_) csv += ",reference_illuminance_lx";
        csv += "\n";
        for (std::size_t i = 0; i < suns.size(); ++i) {
            GlareCell cell{suns[i].azimuth, suns[i].elevation, 0.0};
            for (std::size_t k = 0; k < eyes.size(); ++k) {
                const GlareResult& r = results[k][i];
                cell.illuminanceLx = std::max(cell.illuminanceLx, r.illuminanceLx);
                char row[320];
                std::snprintf(row, sizeof row, "%g,%g,%zu,%g,%g,%g,%.6g,%zu,%.6g", suns[i].azimuth, suns[i].elevation, k,
                              double(eyes[k].x), double(eyes[k].y), double(eyes[k].z), r.illuminanceLx, r.pixels, r.solidAngleSr);
                csv += row;
                if (reference_) csv += "," + number(referenceResults[k][i].illuminanceLx, "%.6g");
                csv += "\n";
            }
            cells.push_back(cell);
        }
        const std::string mapTitle = "glare at the eye: " + scene.name + ", " + options.method +
                                     (eyes.size() > 1 ? ", the most over " + std::to_string(eyes.size()) + " eyes" : "");
        writeFileAtomic(dir / "glare_map.svg", glareMapSvg(cells, worst.sun, mapTitle));
        writeFileAtomic(dir / "glare.csv", csv);
    }

    const GlareView& v = *worstView;
    std::printf("cubetrace glare — %s, %s, %dx%d, %zu eye(s) x %zu sun position(s)\n", scene.name.c_str(), options.method.c_str(),
                options.width, options.height, eyes.size(), suns.size());
    std::printf("  mirror pixels   %zu: %zu leave the scene, %zu blocked, %zu unresolved%s\n", v.exits.size(), v.sky, v.blocked,
                v.unresolved, v.unresolved ? " (not counted)" : "");
    if (v.thin > 0)
        std::fprintf(stderr,
                     "cubetrace: warning: %zu mirror pixel(s) of this view have no pixel of their mirror beside them along x or y (a part "
                     "under two pixels across): their glare takes that part as flat and may be far too bright or too dim; a larger "
                     "--size resolves it\n",
                     v.thin);
    if (worst.sun < 0) {
        std::printf("  worst           no glare\n");
    } else {
        const glm::vec3& eye = eyes[std::size_t(worst.eye)];
        std::printf("  worst           %.4g lx at the eye: sun azimuth %g, elevation %g, eye %g,%g,%g, %zu pixel(s)\n", worst.lux,
                    ws.azimuth, ws.elevation, double(eye.x), double(eye.y), double(eye.z), worstResult.pixels);
    }
    if (reference_) {
        if (referenceWorst.sun < 0) {
            std::printf("  reference worst no glare\n");
        } else {
            const SunAngles& rs = suns[std::size_t(referenceWorst.sun)];
            std::printf("  reference worst %.4g lx: sun azimuth %g, elevation %g (%+.2f %% against it%s)\n", referenceWorst.lux,
                        rs.azimuth, rs.elevation, 100.0 * (worst.lux - referenceWorst.lux) / referenceWorst.lux,
                        referenceWorst.sun == worst.sun && referenceWorst.eye == worst.eye ? ", the same position" : ", another position");
        }
    }
    for (std::size_t l = 0; l < scene.lamps.size(); ++l) {
        double most = 0.0, mostReference = 0.0;
        for (std::size_t k = 0; k < eyes.size(); ++k) {
            most = std::max(most, lampResults[k][l].illuminanceLx);
            if (reference_) mostReference = std::max(mostReference, referenceLampResults[k][l].illuminanceLx);
        }
        std::printf("  lamp            %s (%s): %.4g lx at the eye", scene.lamps[l].name.c_str(), scene.lamps[l].spot ? "spot" : "point", most);
        if (reference_) std::printf(", reference %.4g lx", mostReference);
        std::printf("\n");
    }
    std::printf("  time            trace %.0f ms (%zu eye(s): G-buffer, probes, paths), %zu sun positions %.0f ms",
                traceMs, eyes.size(), suns.size(), evaluateMs);
    if (reference_) std::printf(", reference %.0f ms", referenceMs);
    std::printf("; total %.0f ms\n", totalMs);
    std::printf("  wrote           %s/{%s}\n", dir.string().c_str(), sweep ? "glare.png,glare.json,glare_map.svg,glare.csv" : "glare.png,glare.json");
    return 0;
}

}  // namespace cubetrace::cli
