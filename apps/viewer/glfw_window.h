// A window with an OpenGL 4.5 core context through GLFW, for the interactive viewer. Lives
// outside the library: cubetrace itself renders into whatever context is current and never
// depends on a window system.
#pragma once

#include <memory>
#include <string>

struct GLFWwindow;

namespace cubetrace::viewer {

struct WindowDesc {
    int width = 1280;
    int height = 720;
    std::string title = "cubetrace";
    bool visible = true;
    bool debug = false;  ///< debug context with KHR_debug messages to stderr
};

/// Creates the window and makes its context current. Throws Error(NoOpenGL) when no window
/// or no 4.5 core context can be had (no display, old driver), saying what was found.
class GlfwWindow {
public:
    explicit GlfwWindow(const WindowDesc& desc = {});
    ~GlfwWindow();
    GlfwWindow(const GlfwWindow&) = delete;
    GlfwWindow& operator=(const GlfwWindow&) = delete;

    GLFWwindow* handle() const { return window_; }
    bool shouldClose() const;
    void swapBuffers();
    /// Framebuffer size in pixels (may differ from the window size on high-DPI screens).
    void framebufferSize(int& width, int& height) const;

private:
    GLFWwindow* window_ = nullptr;
};

}  // namespace cubetrace::viewer
