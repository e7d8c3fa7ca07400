// GLSL programs from .glsl files: #include resolution with #line, variants by #define, and
// compile/link errors that name the file and line.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "gl/objects.h"
#include "gl/shader_sources.h"

namespace cubetrace::gl {

using Defines = std::vector<std::pair<std::string, std::string>>;

/// Result of preprocessing one stage: GLSL text and the files its #line numbers refer to.
struct PreprocessedShader {
    std::string text;
    std::vector<std::string> files;  ///< #line's source-string number i means files[i]
};

/// Resolves `#include "path"` (relative to shaders/, each file once) and inserts the defines
/// right after the #version line, which the top-level file must start with. Every jump between
/// files is marked with `#line N F`. Throws Error(Internal) naming file and line for a missing
/// include, an include cycle or a missing #version.
PreprocessedShader preprocessShader(const ShaderSources& sources, std::string_view path, const Defines& defines);

/// Rewrites "F:L(C)" (Mesa) and "F(L)" (NVIDIA) locations in a compiler log into "file.glsl:L".
std::string mapShaderLog(std::string_view log, const std::vector<std::string>& files);

struct ProgramDesc {
    std::string label = {};
    std::vector<std::string> stages = {};  ///< e.g. {"gbuffer.vert.glsl", "gbuffer.frag.glsl"}; stage from the name
    Defines defines = {};
};

/// Compiles and links a program; throws Error(Internal) with the mapped info log on failure.
Program buildProgram(const ShaderSources& sources, const ProgramDesc& desc);

}  // namespace cubetrace::gl
