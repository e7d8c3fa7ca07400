#include "glfw_window.h"

#include <epoxy/gl.h>  // before GLFW, which must not pull in its own GL header

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <cubetrace/error.h>
#include <cubetrace/headless_context.h>

#include "gl/debug.h"

namespace cubetrace::viewer {

namespace {
std::string lastGlfwError() {
    const char* description = nullptr;
    glfwGetError(&description);
    return description ? description : "unknown GLFW error";
}
}  // namespace

GlfwWindow::GlfwWindow(const WindowDesc& desc) {
    if (!glfwInit()) throw Error(ErrorKind::NoOpenGL, "cannot open a window: " + lastGlfwError() + " (is DISPLAY set? try xvfb-run)");
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_OPENGL_DEBUG_CONTEXT, desc.debug ? GLFW_TRUE : GLFW_FALSE);
    glfwWindowHint(GLFW_VISIBLE, desc.visible ? GLFW_TRUE : GLFW_FALSE);
    window_ = glfwCreateWindow(desc.width, desc.height, desc.title.c_str(), nullptr, nullptr);
    if (!window_) {
        const std::string why = lastGlfwError();
        glfwTerminate();
        throw Error(ErrorKind::NoOpenGL, "no OpenGL 4.5 core window: need OpenGL 4.5 core, GLFW says: " + why);
    }
    glfwMakeContextCurrent(window_);
    if (desc.debug) gl::enableDebugOutput(gl::printDebugMessage);
}

GlfwWindow::~GlfwWindow() {
    if (window_) glfwDestroyWindow(window_);
    glfwTerminate();
}

bool GlfwWindow::shouldClose() const { return glfwWindowShouldClose(window_); }

void GlfwWindow::swapBuffers() { glfwSwapBuffers(window_); }

void GlfwWindow::framebufferSize(int& width, int& height) const { glfwGetFramebufferSize(window_, &width, &height); }

}  // namespace cubetrace::viewer
