// The host's OpenGL state around cubetrace's work: a StateGuard saves, at construction, every
// piece of context state cubetrace's passes change or rely on, sets the state they assume, and
// restores the host's at destruction. So a host renderer that calls cubetrace in the middle of
// its frame finds its framebuffer, viewport, program, vertex array, bindings and enables as it
// left them (docs/embedding.md lists them). The public entry points of Renderer take one.
#pragma once

#include <array>

#include "gl/gl.h"

namespace cubetrace::gl {

/// The binding points cubetrace uses and the guard saves: texture and sampler units
/// [0, kGuardedTextureUnits), image units [0, kGuardedImageUnits), indexed storage buffers
/// [0, kGuardedStorageBuffers) and uniform buffers [0, kGuardedUniformBuffers).
inline constexpr int kGuardedTextureUnits = 16;
inline constexpr int kGuardedImageUnits = 8;
inline constexpr int kGuardedStorageBuffers = 8;
inline constexpr int kGuardedUniformBuffers = 4;

class StateGuard {
public:
    StateGuard();
    ~StateGuard();
    StateGuard(const StateGuard&) = delete;
    StateGuard& operator=(const StateGuard&) = delete;

private:
    struct TextureUnit {
        GLint texture2d, texture2dArray, textureCube, textureCubeArray, texture3d, sampler;
    };
    struct ImageUnit {
        GLint name, level, layered, layer, access, format;
    };
    struct IndexedBuffer {
        GLint buffer;
        GLint64 start, size;
    };
    template <std::size_t N>
    static void saveIndexed(std::array<IndexedBuffer, N>& out, GLenum binding, GLenum start, GLenum size);
    template <std::size_t N>
    static void restoreIndexed(const std::array<IndexedBuffer, N>& saved, GLenum target);
    static constexpr GLenum kCaps[] = {GL_DEPTH_TEST,          GL_CULL_FACE,        GL_BLEND,
                                       GL_SCISSOR_TEST,        GL_STENCIL_TEST,     GL_TEXTURE_CUBE_MAP_SEAMLESS,
                                       GL_CLIP_DISTANCE0,      GL_RASTERIZER_DISCARD, GL_FRAMEBUFFER_SRGB,
                                       GL_POLYGON_OFFSET_FILL, GL_PRIMITIVE_RESTART, GL_DEPTH_CLAMP,
                                       GL_SAMPLE_ALPHA_TO_COVERAGE, GL_SAMPLE_COVERAGE, GL_COLOR_LOGIC_OP,
                                       GL_MULTISAMPLE,         GL_DITHER};
    std::array<GLboolean, std::size(kCaps)> caps_{};
    GLint drawFramebuffer_ = 0, readFramebuffer_ = 0, program_ = 0, vertexArray_ = 0, activeTexture_ = 0;
    GLint viewport_[4] = {}, scissor_[4] = {};
    GLint depthFunc_ = 0, cullFace_ = 0, frontFace_ = 0, polygonMode_[2] = {}, clipOrigin_ = 0, clipDepth_ = 0;
    GLboolean depthMask_ = GL_TRUE, colorMask_[4] = {};
    /// Per face (0: front, 1: back): stencil function, reference, value mask, write mask, and
    /// the fail, depth-fail and pass operations.
    struct Stencil {
        GLint func, ref, valueMask, writeMask, fail, depthFail, pass;
    };
    std::array<Stencil, 2> stencil_{};
    GLdouble depthRange_[2] = {};
    GLint packAlignment_ = 4, unpackAlignment_ = 4, packRowLength_ = 0, unpackRowLength_ = 0, unpackImageHeight_ = 0;
    GLint arrayBuffer_ = 0, dispatchIndirect_ = 0, drawIndirect_ = 0, pixelPack_ = 0, pixelUnpack_ = 0;
    GLint storageBuffer_ = 0, uniformBuffer_ = 0;
    std::array<TextureUnit, kGuardedTextureUnits> units_{};
    std::array<ImageUnit, kGuardedImageUnits> images_{};
    std::array<IndexedBuffer, kGuardedStorageBuffers> storage_{};
    std::array<IndexedBuffer, kGuardedUniformBuffers> uniforms_{};
};

}  // namespace cubetrace::gl
