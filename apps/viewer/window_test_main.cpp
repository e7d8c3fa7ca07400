// Windowed-context check, run by ctest under xvfb-run: a GLFW window gets a 4.5 core context,
// the library renders a frame into it, and the image matches the headless render exactly
// (the same driver, the same passes).
#include <cstdio>

#include <cubetrace/error.h>
#include <cubetrace/headless_context.h>
#include <cubetrace/renderer.h>

#include "glfw_window.h"

int main() {
    namespace ct = cubetrace;
    try {
        const ct::Scene scene = ct::loadScene("torus");
        const ct::RenderOptions options{.width = 64, .height = 48, .probeSize = 32};
        ct::Image windowed;
        {
            ct::viewer::GlfwWindow window({.width = 64, .height = 48, .visible = false, .debug = true});
            std::printf("window context: %s, %s\n", ct::glVersion().c_str(), ct::glRenderer().c_str());
            ct::Renderer renderer(scene, options);
            windowed = renderer.render();
            window.swapBuffers();
        }
        ct::HeadlessContext headless;
        ct::Renderer renderer(scene, options);
        const ct::Image offscreen = renderer.render();
        if (windowed.rgba != offscreen.rgba) {
            std::printf("FAILED: the windowed and headless renders differ\n");
            return 1;
        }
        std::printf("1 passed, 0 failed\n");
        return 0;
    } catch (const ct::Error& e) {
        std::printf("FAILED: %s\n", e.what());
        return 1;
    }
}
