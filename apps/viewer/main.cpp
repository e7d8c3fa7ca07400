// cubetrace-view: the interactive viewer. Fly around a scene, move mirrors and probes, switch
// methods and debug views, and watch what each frame costs; or run a script for a fixed
// number of frames and take screenshots (tests, reproducible captures). docs/viewer.md has
// the keys and the script language. Exit codes as the cubetrace tool: 0 ok, 1 internal error,
// 2 bad usage, 3 bad input, 4 no suitable OpenGL (or no display).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include <epoxy/gl.h>  // before GLFW, which must not pull in its own GL header
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <CLI/CLI.hpp>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <cubetrace/error.h>
#include <cubetrace/headless_context.h>
#include <cubetrace/image_io.h>

#include "args.h"
#include "camera_control.h"
#include "glfw_window.h"
#include "panel.h"
#include "script.h"
#include "tool_args.h"
#include "viewer.h"

namespace ct = cubetrace;
namespace cv = cubetrace::viewer;
namespace fs = std::filesystem;

namespace {

/// Keys since the last frame (GLFW calls back during glfwPollEvents). Fly keys move the camera
/// for as long as they were held, as far as the polls can tell: a key pressed and released
/// between two frames (a tap, at a few frames per second on llvmpipe) flies for kTapSeconds.
struct KeyQueue {
    struct Held {
        double since = 0.0;    ///< when the press was seen
        double counted = 0.0;  ///< seconds of it already flown
    };
    std::vector<int> keys;              ///< presses and repeats, in order
    std::map<int, Held> held;           ///< keys down now
    std::map<int, double> heldSeconds;  ///< keys released since the last frame: seconds still to fly
    double scroll = 0.0;
};
KeyQueue gKeys;
constexpr double kTapSeconds = 0.1;

void onKey(GLFWwindow*, int key, int, int action, int) {
    const double now = glfwGetTime();
    if (action == GLFW_RELEASE) {  // always, so that no key stays stuck behind the panel
        if (auto it = gKeys.held.find(key); it != gKeys.held.end()) {
            const double total = std::max(now - it->second.since, kTapSeconds);
            gKeys.heldSeconds[key] += std::max(0.0, total - it->second.counted);
            gKeys.held.erase(it);
        }
        return;
    }
    if (ImGui::GetIO().WantCaptureKeyboard) return;
    // Held down, only the mirror edit keys repeat: a held toggle would flicker, a held P would
    // add probes by the dozen.
    constexpr int kRepeating[] = {GLFW_KEY_LEFT, GLFW_KEY_RIGHT, GLFW_KEY_UP, GLFW_KEY_DOWN, GLFW_KEY_PAGE_UP,
                                  GLFW_KEY_PAGE_DOWN, GLFW_KEY_LEFT_BRACKET, GLFW_KEY_RIGHT_BRACKET, GLFW_KEY_MINUS,
                                  GLFW_KEY_EQUAL};
    if (action == GLFW_REPEAT && std::find(std::begin(kRepeating), std::end(kRepeating), key) == std::end(kRepeating)) return;
    gKeys.keys.push_back(key);
    if (action == GLFW_PRESS) gKeys.held[key] = {now, 0.0};
}

/// Seconds `key` was down since the last call for it (a held key up to now).
double heldSeconds(int key, double now) {
    double seconds = 0.0;
    if (auto it = gKeys.heldSeconds.find(key); it != gKeys.heldSeconds.end()) {
        seconds = it->second;
        gKeys.heldSeconds.erase(it);
    }
    if (auto it = gKeys.held.find(key); it != gKeys.held.end()) {
        const double total = now - it->second.since;
        seconds += std::max(0.0, total - it->second.counted);
        it->second.counted = std::max(it->second.counted, total);
    }
    return seconds;
}

void onScroll(GLFWwindow*, double, double y) {
    if (!ImGui::GetIO().WantCaptureMouse) gKeys.scroll += y;
}

struct Input {
    bool looking = false;
    bool dragging = false;
    glm::vec3 dragCenter{0.0f};  ///< the dragged mirror's centre, where the drag plane lies
    double lastX = 0.0, lastY = 0.0;
};

/// Left drag on the image moves the selected mirror in the plane facing the camera through its
/// centre, so it follows the cursor; with Shift it turns the mirror instead, half a degree per
/// pixel (across: about the vertical axis Y, up and down: about X).
void dragMirror(GLFWwindow* window, cv::Viewer& viewer, Input& input, double dx, double dy, bool pressed) {
    const int selected = viewer.selectedMirror();
    if (!pressed || selected < 0) {
        input.dragging = false;
        return;
    }
    const ct::Camera& camera = viewer.scene().camera;
    if (!input.dragging) {
        input.dragging = true;
        input.dragCenter = viewer.scene().worldBounds(viewer.scene().meshes[viewer.mirrors()[std::size_t(selected)]]).center();
        return;
    }
    if (dx == 0.0 && dy == 0.0) return;
    cv::MirrorEdit edit = viewer.mirrorEdit(selected);
    const cv::CameraFrame f = cv::cameraFrame(camera);
    if (glfwGetKey(window, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS) {
        edit.rotationDegrees.y += float(dx) * 0.5f;
        edit.rotationDegrees.x += float(dy) * 0.5f;
    } else {
        int windowWidth = 0, windowHeight = 0;
        glfwGetWindowSize(window, &windowWidth, &windowHeight);
        const float depth = std::max(1e-3f, glm::dot(input.dragCenter - camera.position, f.forward));
        const float perPixel = 2.0f * depth * std::tan(glm::radians(camera.fovYDegrees) * 0.5f) / float(std::max(1, windowHeight));
        const glm::vec3 delta = (float(dx) * f.right - float(dy) * f.up) * perPixel;
        edit.offset += delta;
        input.dragCenter += delta;
    }
    viewer.setMirrorEdit(selected, edit);
}

/// Keys and mouse onto the viewer: flying by how long keys were held, presses as actions.
void handleInput(GLFWwindow* window, cv::Viewer& viewer, cv::PanelState& panel, Input& input,
                 const fs::path& screenshotDir, int& screenshotCount) {
    const ImGuiIO& io = ImGui::GetIO();
    ct::Camera& camera = viewer.camera();
    {
        const double now = glfwGetTime();
        const float fast = glfwGetKey(window, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS ? 4.0f : 1.0f;
        const float speed = panel.flySpeed * fast;
        auto axis = [&](int plus, int minus) { return float(heldSeconds(plus, now) - heldSeconds(minus, now)) * speed; };
        const float forward = axis(GLFW_KEY_W, GLFW_KEY_S), right = axis(GLFW_KEY_D, GLFW_KEY_A), up = axis(GLFW_KEY_E, GLFW_KEY_Q);
        if (forward != 0.0f || right != 0.0f || up != 0.0f) cv::flyCamera(camera, forward, right, up);
    }
    // Right mouse button held: look around (the left one belongs to the panel).
    double x = 0.0, y = 0.0;
    glfwGetCursorPos(window, &x, &y);
    const bool looking = glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS && !io.WantCaptureMouse;
    if (looking && input.looking) cv::lookCamera(camera, float(input.lastX - x) * 0.2f, float(input.lastY - y) * 0.2f);
    input.looking = looking;
    const bool dragging = glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS && (input.dragging || !io.WantCaptureMouse);
    try {
        dragMirror(window, viewer, input, x - input.lastX, y - input.lastY, dragging);
    } catch (const ct::Error& e) {
        panel.lastError = e.what();
        input.dragging = false;
    }
    input.lastX = x;
    input.lastY = y;
    if (gKeys.scroll != 0.0)
        panel.flySpeed = std::clamp(panel.flySpeed * float(std::pow(1.2, gKeys.scroll)), panel.flySpeedMin, panel.flySpeedMax);
    gKeys.scroll = 0.0;

    // A mirror edit key moves it by what a twentieth of a second of flight covers: in step with
    // the scene's size and the speed the user picked.
    const float moveStep = 0.05f * panel.flySpeed;
    const std::vector<std::string> views = cv::viewKinds();
    for (int key : std::exchange(gKeys.keys, {})) {
        try {
            const int selected = viewer.selectedMirror();
            std::optional<cv::MirrorEdit> edit;
            if (selected >= 0) edit = viewer.mirrorEdit(selected);
            const cv::CameraFrame f = cv::cameraFrame(camera);
            // Mirror moves in the camera's horizontal plane, so "left" is left on screen.
            glm::vec3 flatForward = f.forward - glm::dot(f.forward, glm::normalize(camera.up)) * glm::normalize(camera.up);
            flatForward = glm::length(flatForward) > 1e-4f ? glm::normalize(flatForward) : f.up;
            bool edited = true;
            switch (key) {
                case GLFW_KEY_ESCAPE: glfwSetWindowShouldClose(window, GLFW_TRUE); edited = false; break;
                case GLFW_KEY_R: viewer.resetCamera(); edited = false; break;
                case GLFW_KEY_H: panel.visible = !panel.visible; edited = false; break;
                case GLFW_KEY_M: viewer.markers = !viewer.markers; edited = false; break;
                case GLFW_KEY_SPACE: viewer.animate = !viewer.animate; edited = false; break;
                case GLFW_KEY_B: viewer.rebakeEveryFrame = !viewer.rebakeEveryFrame; edited = false; break;
                case GLFW_KEY_P: viewer.addProbe(camera.position); edited = false; break;
                case GLFW_KEY_F2: panel.screenshotRequested = true; edited = false; break;
                case GLFW_KEY_TAB:
                    if (!viewer.mirrors().empty()) viewer.selectMirror((selected + 1) % int(viewer.mirrors().size()));
                    edited = false;
                    break;
                case GLFW_KEY_LEFT: if (edit) edit->offset -= moveStep * f.right; break;
                case GLFW_KEY_RIGHT: if (edit) edit->offset += moveStep * f.right; break;
                case GLFW_KEY_UP: if (edit) edit->offset += moveStep * flatForward; break;
                case GLFW_KEY_DOWN: if (edit) edit->offset -= moveStep * flatForward; break;
                case GLFW_KEY_PAGE_UP: if (edit) edit->offset += moveStep * glm::normalize(camera.up); break;
                case GLFW_KEY_PAGE_DOWN: if (edit) edit->offset -= moveStep * glm::normalize(camera.up); break;
                case GLFW_KEY_LEFT_BRACKET: if (edit) edit->rotationDegrees.y -= 5.0f; break;
                case GLFW_KEY_RIGHT_BRACKET: if (edit) edit->rotationDegrees.y += 5.0f; break;
                case GLFW_KEY_MINUS: if (edit) edit->scale *= 0.95f; break;
                case GLFW_KEY_EQUAL: if (edit) edit->scale *= 1.05f; break;
                default:
                    edited = false;
                    if (key >= GLFW_KEY_1 && key < GLFW_KEY_1 + int(views.size())) viewer.view = views[std::size_t(key - GLFW_KEY_1)];
            }
            if (edited && edit) viewer.setMirrorEdit(selected, *edit);
        } catch (const ct::Error& e) {
            panel.lastError = e.what();
        }
    }
    if (panel.screenshotRequested) {
        panel.screenshotRequested = false;
        // The next free number, so screenshots of earlier sessions stay. Taken after this frame.
        char name[32];
        do std::snprintf(name, sizeof name, "view-%03d.png", screenshotCount++);
        while (fs::exists(screenshotDir / name) && screenshotCount < 100000);
        viewer.requestScreenshot(screenshotDir / name);
    }
}

/// Dear ImGui on the window's context; its GLFW callbacks chain to ours (installed first).
class ImGuiLayer {
public:
    explicit ImGuiLayer(GLFWwindow* window) {
        IMGUI_CHECKVERSION();
        ImGui::CreateContext();
        ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini beside whatever folder we run in
        ImGui::StyleColorsDark();
        ImGui_ImplGlfw_InitForOpenGL(window, true);
        ImGui_ImplOpenGL3_Init("#version 450 core");
    }
    ~ImGuiLayer() {
        ImGui_ImplOpenGL3_Shutdown();
        ImGui_ImplGlfw_Shutdown();
        ImGui::DestroyContext();
    }
    ImGuiLayer(const ImGuiLayer&) = delete;
    ImGuiLayer& operator=(const ImGuiLayer&) = delete;
};

/// The window's back buffer as it is about to be shown, panel included (for docs, bug reports).
void writeWindow(const fs::path& png, int width, int height) {
    ct::Image image{width, height, std::vector<std::uint8_t>(std::size_t(width) * std::size_t(height) * 4)};
    std::vector<std::uint8_t> rows(image.rgba.size());
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rows.data());
    const std::size_t row = std::size_t(width) * 4;
    for (int y = 0; y < height; ++y)  // GL's rows run bottom to top
        std::copy_n(rows.begin() + std::ptrdiff_t(std::size_t(height - 1 - y) * row), row,
                    image.rgba.begin() + std::ptrdiff_t(std::size_t(y) * row));
    for (std::size_t i = 3; i < image.rgba.size(); i += 4) image.rgba[i] = 255;  // the window is opaque
    ct::writePng(png, image);
    std::printf("wrote %s (the window, panel included)\n", png.string().c_str());
}

struct ViewArgs {
    ct::cli::SceneArgs scene;
    ct::cli::FrameArgs frame;
    int frames = -1;
    std::string screenshot, windowShot, script, screenshotDir = "out";
    bool glDebug = false, vsync = false, noPanel = false;
};

int run(const ViewArgs& args) {
    std::optional<cv::Script> script;
    if (!args.script.empty()) script = cv::loadScript(args.script);
    // A line due at a frame the run never reaches would be skipped without a word.
    if (script && args.frames >= 0) {
        CT_CHECK_AS(ct::ErrorKind::Usage, script->lastFrame() < args.frames)
            << args.script << ": a line is due at frame " << script->lastFrame() << ", but --frames " << args.frames
            << " ends the run after frame " << args.frames - 1;
    }
    CT_CHECK_AS(ct::ErrorKind::Usage, args.windowShot.empty() || args.frames >= 0)
        << "--window-screenshot needs --frames (it is written after the last frame)";
    const ct::RenderOptions requested = args.frame.options();
    // Fail before the window opens, not after the frames ran.
    for (const std::string& path : {args.screenshot, args.windowShot}) {
        if (path.empty()) continue;
        const fs::path shot(path);
        std::error_code ec;
        if (shot.has_parent_path()) fs::create_directories(shot.parent_path(), ec);  // a failure shows below
        ct::checkWritable(shot);
    }
    ct::Scene scene = args.scene.load();

    cv::GlfwWindow window({.width = requested.width, .height = requested.height, .title = "cubetrace-view — " + scene.name,
                           .debug = args.glDebug});
    glfwSwapInterval(args.vsync ? 1 : 0);
    glfwSetKeyCallback(window.handle(), onKey);
    glfwSetScrollCallback(window.handle(), onScroll);
    ImGuiLayer imgui(window.handle());
    std::printf("cubetrace-view %s — %s, %s\n", CUBETRACE_VERSION, ct::glRenderer().c_str(), ct::glVersion().c_str());

    // The render fills the window's framebuffer, whatever size the window system gave it.
    ct::RenderOptions options = requested;
    window.framebufferSize(options.width, options.height);
    cv::Viewer viewer(std::move(scene), options, args.scene.scene);
    cv::PanelState panel;
    panel.visible = !args.noPanel;
    cv::fitFlySpeed(panel, viewer.scene().worldBounds());  // a tenth of the scene per second
    Input input;
    int screenshotCount = 0;
    std::string shownName = viewer.scene().name;  // in the window title
    // Scripted runs advance the dynamic scene by a fixed 1/60 s per frame, so they repeat exactly.
    const bool scripted = args.frames >= 0;
    double fpsFrames = 0.0, fpsSeconds = 0.0;  // over the run, the first frames (set-up) left out
    constexpr int kWarmUpFrames = 3;
    // A script line or a frame that fails ends a scripted run (its exit code says why); in an
    // interactive one the panel shows the message and the viewer goes on as it was.
    auto attempt = [&](const auto& step) {
        try {
            step();
        } catch (const ct::Error& e) {
            if (scripted) throw;
            panel.lastError = e.what();
        }
    };
    auto last = std::chrono::steady_clock::now();
    for (int frame = 0; !window.shouldClose() && (!scripted || frame < args.frames); ++frame) {
        glfwPollEvents();
        // Frame time: from one frame's start to the next, presenting included.
        const auto now = std::chrono::steady_clock::now();
        const double wall = std::chrono::duration<double>(now - last).count();
        last = now;
        if (frame > 0) {
            viewer.cost.frameMs = 1000.0 * wall;
            viewer.cost.fps = viewer.cost.fps > 0.0 ? 0.9 * viewer.cost.fps + 0.1 / wall : 1.0 / wall;
            if (frame > kWarmUpFrames) {
                fpsFrames += 1.0;
                fpsSeconds += wall;
            }
        }
        const double dt = scripted ? 1.0 / 60.0 : (frame > 0 ? wall : 0.0);

        int width = 0, height = 0;
        window.framebufferSize(width, height);
        if (width == 0 || height == 0) {  // minimised: wait, and do not count the frame
            glfwWaitEvents();
            --frame;
            continue;
        }
        attempt([&] { viewer.setSize(width, height); });
        if (script)
            for (const cv::ScriptCommand* c : script->commandsAt(frame)) attempt([&] { viewer.apply(*c, script->source); });

        ImGui_ImplOpenGL3_NewFrame();
        ImGui_ImplGlfw_NewFrame();
        ImGui::NewFrame();
        handleInput(window.handle(), viewer, panel, input, args.screenshotDir, screenshotCount);
        attempt([&] { viewer.renderFrame(dt); });
        if (viewer.scene().name != shownName) {  // File > Open
            shownName = viewer.scene().name;
            cv::fitFlySpeed(panel, viewer.scene().worldBounds());
            panel.probeBudget = 0;
            glfwSetWindowTitle(window.handle(), ("cubetrace-view — " + shownName).c_str());
        }
        glBlitNamedFramebuffer(viewer.shownFramebuffer(), 0, 0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT,
                               GL_NEAREST);
        drawPanel(viewer, panel);
        if (panel.quitRequested) glfwSetWindowShouldClose(window.handle(), GLFW_TRUE);
        drawProbeMarkers(viewer);
        ImGui::Render();
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        glViewport(0, 0, width, height);
        ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
        if (!args.windowShot.empty() && scripted && frame + 1 == args.frames) writeWindow(args.windowShot, width, height);
        window.swapBuffers();
        // Without vsync nothing waits for the GPU: finish here so the frame time is the frame's.
        if (!args.vsync) glFinish();
        for (const fs::path& p : viewer.takeScreenshotRequests())
            attempt([&] {
                viewer.screenshot(p);
                std::printf("frame %d: wrote %s\n", frame, p.string().c_str());
                panel.lastMessage = "wrote " + p.string() + " and its .json";
            });
    }
    if (!args.screenshot.empty()) {
        viewer.screenshot(args.screenshot);
        std::printf("wrote %s and %s\n", args.screenshot.c_str(), fs::path(args.screenshot).replace_extension(".json").string().c_str());
    }
    if (fpsFrames > 0.0 && fpsSeconds > 0.0)
        std::printf("%.0f frames after warm-up: %.2f fps (%.1f ms per frame) at %dx%d, %s on %s\n", fpsFrames,
                    fpsFrames / fpsSeconds, 1000.0 * fpsSeconds / fpsFrames, viewer.options().width, viewer.options().height,
                    viewer.options().method.c_str(), viewer.scene().name.c_str());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"cubetrace-view: the interactive viewer (keys and script language: docs/viewer.md)"};
    app.set_version_flag("--version", std::string("cubetrace-view ") + CUBETRACE_VERSION);
    ViewArgs args;
    args.frame.size = "1280x720";
    args.scene.add(&app);
    args.frame.add(&app);
    app.add_option("--frames", args.frames, "run this many frames, then exit (scripted mode: 1/60 s per frame)")
        ->check(CLI::Range(1, 10'000'000));
    app.add_option("--script", args.script, "apply this script's commands frame by frame");
    app.add_option("--screenshot", args.screenshot, "after the last frame, write the view here (PNG, stats JSON beside it)");
    app.add_option("--window-screenshot", args.windowShot,
                   "with --frames: also write the whole window after the last frame, panel included (PNG)");
    app.add_option("--screenshot-dir", args.screenshotDir, "folder for F2 screenshots")->capture_default_str();
    app.add_flag("--gl-debug", args.glDebug, "debug context, GL messages to stderr");
    app.add_flag("--vsync", args.vsync, "wait for the display's refresh (off: frames as fast as they render)");
    app.add_flag("--no-panel", args.noPanel, "start with the panel hidden (H shows it)");
    return ct::cli::runTool("cubetrace-view", app, argc, argv, [&] { return run(args); });
}
