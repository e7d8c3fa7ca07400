// A window-less OpenGL 4.5 core context through EGL: the device platform first (NVIDIA GPUs
// without a display), then Mesa's surfaceless platform (llvmpipe on machines without a GPU).
#pragma once

#include <memory>
#include <string>

namespace cubetrace {

struct HeadlessContextOptions {
    /// Request a debug context and route KHR_debug errors to stderr (tests install their own handler).
    bool debug = false;
    /// "auto" (device, then surfaceless), "device" or "surfaceless"; the environment variable
    /// CUBETRACE_EGL_PLATFORM overrides it.
    std::string platform = "auto";
};

/// Creates the context and makes it current on the calling thread. Throws Error(NoOpenGL)
/// with what was found and what is needed when no OpenGL 4.5 core context can be made.
class HeadlessContext {
public:
    explicit HeadlessContext(const HeadlessContextOptions& options = {});
    ~HeadlessContext();
    HeadlessContext(const HeadlessContext&) = delete;
    HeadlessContext& operator=(const HeadlessContext&) = delete;

    /// Which EGL platform gave the context: "device" or "surfaceless".
    const std::string& platform() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// GL_RENDERER / GL_VERSION of the current context.
std::string glRenderer();
std::string glVersion();
/// True when the current context is a software rasterizer (llvmpipe, softpipe, swrast), where
/// timer queries are unreliable and passes are timed with glFinish and a steady clock.
bool isSoftwareRenderer();

}  // namespace cubetrace
