#include <cubetrace/headless_context.h>

#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include <epoxy/egl.h>

#include <cubetrace/error.h>

#include "gl/debug.h"
#include "gl/gl.h"

namespace cubetrace {

namespace {

constexpr int kRequiredMajor = 4;
constexpr int kRequiredMinor = 5;

bool hasExtension(const char* list, const char* name) {
    if (!list) return false;
    const std::size_t n = std::strlen(name);
    for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n)
        if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
    return false;
}

EGLContext createContext(EGLDisplay display, bool debug, bool requireVersion) {
    if (!eglBindAPI(EGL_OPENGL_API)) return EGL_NO_CONTEXT;
    const EGLint configAttribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint count = 0;
    if (!eglChooseConfig(display, configAttribs, &config, 1, &count) || count == 0) {
        // Surfaceless displays may offer no configs at all; EGL_KHR_no_config_context covers that.
        if (!hasExtension(eglQueryString(display, EGL_EXTENSIONS), "EGL_KHR_no_config_context")) return EGL_NO_CONTEXT;
        config = EGL_NO_CONFIG_KHR;
    }
    std::vector<EGLint> attribs;
    if (requireVersion) {
        attribs = {EGL_CONTEXT_MAJOR_VERSION, kRequiredMajor, EGL_CONTEXT_MINOR_VERSION, kRequiredMinor,
                   EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT};
        if (debug) attribs.insert(attribs.end(), {EGL_CONTEXT_OPENGL_DEBUG, EGL_TRUE});
    }
    attribs.push_back(EGL_NONE);
    return eglCreateContext(display, config, EGL_NO_CONTEXT, attribs.data());
}

std::vector<EGLDisplay> deviceDisplays() {
    std::vector<EGLDisplay> out;
    const char* clientExt = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!hasExtension(clientExt, "EGL_EXT_device_enumeration") || !hasExtension(clientExt, "EGL_EXT_platform_device"))
        return out;
    EGLint n = 0;
    if (!eglQueryDevicesEXT(0, nullptr, &n) || n <= 0) return out;
    std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(n));
    if (!eglQueryDevicesEXT(n, devices.data(), &n)) return out;
    for (EGLint i = 0; i < n; ++i) {
        // Mesa lists a software device too; skip it here so llvmpipe comes through the
        // surfaceless platform, the path the tests are written for.
        const char* devExt = eglQueryDeviceStringEXT(devices[std::size_t(i)], EGL_EXTENSIONS);
        if (hasExtension(devExt, "EGL_MESA_device_software")) continue;
        EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[std::size_t(i)], nullptr);
        if (d != EGL_NO_DISPLAY) out.push_back(d);
    }
    return out;
}

EGLDisplay surfacelessDisplay() {
    const char* clientExt = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!hasExtension(clientExt, "EGL_MESA_platform_surfaceless")) return EGL_NO_DISPLAY;
    return eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
}

}  // namespace

struct HeadlessContext::Impl {
    EGLDisplay display = EGL_NO_DISPLAY;
    EGLContext context = EGL_NO_CONTEXT;
    std::string platform;
};

HeadlessContext::HeadlessContext(const HeadlessContextOptions& options) : impl_(std::make_unique<Impl>()) {
    std::string platform = options.platform;
    if (const char* env = std::getenv("CUBETRACE_EGL_PLATFORM")) platform = env;
    CT_CHECK_AS(ErrorKind::Usage, platform == "auto" || platform == "device" || platform == "surfaceless")
        << "EGL platform '" << platform << "' is not one of auto, device, surfaceless";

    std::vector<std::pair<EGLDisplay, std::string>> candidates;
    if (platform != "surfaceless")
        for (EGLDisplay d : deviceDisplays()) candidates.emplace_back(d, "device");
    if (platform != "device")
        if (EGLDisplay d = surfacelessDisplay(); d != EGL_NO_DISPLAY) candidates.emplace_back(d, "surfaceless");

    std::string found;  // what each display offered, for the error message
    for (const auto& [display, name] : candidates) {
        EGLint major = 0, minor = 0;
        if (!eglInitialize(display, &major, &minor)) continue;
        const char* ext = eglQueryString(display, EGL_EXTENSIONS);
        if (!hasExtension(ext, "EGL_KHR_surfaceless_context")) {
            found += "; " + name + ": no EGL_KHR_surfaceless_context";
            eglTerminate(display);
            continue;
        }
        EGLContext ctx = createContext(display, options.debug, true);
        if (ctx != EGL_NO_CONTEXT && eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
            GLint glMajor = 0, glMinor = 0;
            glGetIntegerv(GL_MAJOR_VERSION, &glMajor);
            glGetIntegerv(GL_MINOR_VERSION, &glMinor);
            if (glMajor > kRequiredMajor || (glMajor == kRequiredMajor && glMinor >= kRequiredMinor)) {
                impl_->display = display;
                impl_->context = ctx;
                impl_->platform = name;
                if (options.debug) gl::enableDebugOutput(gl::printDebugMessage);
                return;
            }
            found += "; " + name + ": OpenGL " + glVersion() + " (" + glRenderer() + ")";
        } else {
            // Ask for any context, only to say what this driver does offer.
            if (ctx != EGL_NO_CONTEXT) eglDestroyContext(display, ctx);
            ctx = createContext(display, false, false);
            if (ctx != EGL_NO_CONTEXT && eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx))
                found += "; " + name + ": OpenGL " + glVersion() + " (" + glRenderer() + ")";
            else
                found += "; " + name + ": no OpenGL context (EGL error 0x" + [] {
                    char buf[16];
                    std::snprintf(buf, sizeof buf, "%04x", unsigned(eglGetError()));
                    return std::string(buf);
                }() + ")";
        }
        eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        if (ctx != EGL_NO_CONTEXT) eglDestroyContext(display, ctx);
        eglTerminate(display);
    }
    if (candidates.empty())
        found = platform == "device" ? "; no EGL device, the only platform asked for (a GPU driver's EGL; platform auto falls back to "
                                       "Mesa's surfaceless one)"
                : platform == "surfaceless" ? "; no EGL surfaceless platform (install libegl-mesa0 and libgl1-mesa-dri)"
                                            : "; no EGL device or surfaceless platform (install libegl-mesa0 and libgl1-mesa-dri)";
    throw Error(ErrorKind::NoOpenGL, "no OpenGL 4.5 core context: need OpenGL 4.5 core through EGL, found" +
                                         found.substr(1));
}

HeadlessContext::~HeadlessContext() {
    if (impl_ && impl_->context != EGL_NO_CONTEXT) {
        eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(impl_->display, impl_->context);
        eglTerminate(impl_->display);
    }
}

const std::string& HeadlessContext::platform() const { return impl_->platform; }

std::string glRenderer() {
    const auto* s = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    return s ? s : "unknown";
}

std::string glVersion() {
    const auto* s = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    return s ? s : "unknown";
}

bool isSoftwareRenderer() {
    const std::string r = glRenderer();
    return r.find("llvmpipe") != std::string::npos || r.find("softpipe") != std::string::npos ||
           r.find("swrast") != std::string::npos;
}

}  // namespace cubetrace
