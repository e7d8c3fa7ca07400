// Texel sizes of the sized internal formats the library allocates: what a texture takes and
// what one fetch of it reads (bytes per ray, docs/accuracy.md). One constexpr switch, so a
// format and its size are checked at compile time where both are constants.
#pragma once

#include <cstddef>

#include "gl/gl.h"

namespace cubetrace::gl {

/// Bytes of one texel of `format`; 0 for a format not listed here, so that a check against a
/// size fails rather than passes.
constexpr std::size_t texelBytes(GLenum format) {
    switch (format) {
        case GL_R32F:
        case GL_DEPTH_COMPONENT32F:
        case GL_RGBA8:
        case GL_SRGB8_ALPHA8: return 4;
        case GL_RG32F:
        case GL_RG32UI:
        case GL_RGBA16F: return 8;
        case GL_RGBA32F:
        case GL_RGBA32UI: return 16;
        default: return 0;
    }
}

}  // namespace cubetrace::gl
