// Where GLSL text comes from: the copies embedded at build time (cmake/EmbedShaders.cmake), or
// a folder on disk for hot reload and for tests that inject a shader.
#pragma once

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace cubetrace::gl {

struct EmbeddedShader {
    std::string_view path;  ///< relative to shaders/, e.g. "common/shading.glsl"
    std::string_view text;
};

/// Every shaders/**/*.glsl of the source tree, embedded in the binary.
const std::span<const EmbeddedShader> embeddedShaders();

/// Looks shader files up by their path relative to shaders/.
class ShaderSources {
public:
    /// Embedded sources; with a directory, files found there win over the embedded copies.
    /// The CUBETRACE_SHADER_DIR environment variable sets the directory when none is given.
    explicit ShaderSources(std::optional<std::filesystem::path> overrideDir = std::nullopt);
    /// Replaces one file's text outright (a host's common/surface_shading.glsl: RenderOptions::
    /// surfaceShading); wins over the folder and the embedded copy.
    void replace(std::string path, std::string text);
    /// The text of a file, or nullopt when neither the folder nor the embedded set has it.
    std::optional<std::string> find(std::string_view path) const;

private:
    std::optional<std::filesystem::path> overrideDir_;
    std::vector<std::pair<std::string, std::string>> replaced_;
};

}  // namespace cubetrace::gl
