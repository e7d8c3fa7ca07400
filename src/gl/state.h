// The host's OpenGL state around cubetrace's work: a StateGuard saves, at construction, every
// piece of context state cubetrace's passes change or rely on, sets the state they assume, and
// restores the host's at destruction. So a host renderer that calls cubetrace in the middle of
// its frame finds its framebuffer, viewport, program, vertex array, bindings and enables as it
// left them (docs/embedding.md lists them). The public entry points of Renderer take one.
#pragma once

#include <array>
#include <utility>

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
    /// Per draw buffer (blend enable, colour mask) and per viewport index (viewport, scissor box
    /// and test, depth range): glEnable, glColorMask, glViewport and the like set every index,
    /// so a host's indexed state is saved index by index.
    static constexpr int kDrawBuffers = 8, kViewports = 16;  ///< GL 4.5's minimum maxima
    struct DrawBuffer {
        GLboolean blend, colorMask[4];
    };
    struct ViewportIndex {
        GLfloat viewport[4];
        GLint scissor[4];
        GLboolean scissorTest;
        GLdouble depthRange[2];
    };
    std::array<DrawBuffer, kDrawBuffers> drawBuffers_{};
    std::array<ViewportIndex, kViewports> viewports_{};
    GLint depthFunc_ = 0, cullFace_ = 0, frontFace_ = 0, polygonMode_[2] = {}, clipOrigin_ = 0, clipDepth_ = 0;
    GLboolean depthMask_ = GL_TRUE;
    /// Per face (0: front, 1: back): stencil function, reference, value mask, write mask, and
    /// the fail, depth-fail and pass operations.
    struct Stencil {
        GLint func, ref, valueMask, writeMask, fail, depthFail, pass;
    };
    std::array<Stencil, 2> stencil_{};
    /// Every pixel-store parameter, with GL's default (what the passes assume): a host's skips
    /// or alignment made uploads read past their data (a crash in the driver's memcpy).
    static constexpr std::pair<GLenum, GLint> kPixelStore[] = {
        {GL_PACK_SWAP_BYTES, 0},     {GL_PACK_LSB_FIRST, 0},    {GL_PACK_ROW_LENGTH, 0},   {GL_PACK_IMAGE_HEIGHT, 0},
        {GL_PACK_SKIP_ROWS, 0},      {GL_PACK_SKIP_PIXELS, 0},  {GL_PACK_SKIP_IMAGES, 0},  {GL_PACK_ALIGNMENT, 4},
        {GL_UNPACK_SWAP_BYTES, 0},   {GL_UNPACK_LSB_FIRST, 0},  {GL_UNPACK_ROW_LENGTH, 0}, {GL_UNPACK_IMAGE_HEIGHT, 0},
        {GL_UNPACK_SKIP_ROWS, 0},    {GL_UNPACK_SKIP_PIXELS, 0}, {GL_UNPACK_SKIP_IMAGES, 0}, {GL_UNPACK_ALIGNMENT, 4}};
    std::array<GLint, std::size(kPixelStore)> pixelStore_{};
    GLint arrayBuffer_ = 0, dispatchIndirect_ = 0, drawIndirect_ = 0, pixelPack_ = 0, pixelUnpack_ = 0, queryBuffer_ = 0;
    GLint storageBuffer_ = 0, uniformBuffer_ = 0;
    std::array<TextureUnit, kGuardedTextureUnits> units_{};
    std::array<ImageUnit, kGuardedImageUnits> images_{};
    std::array<IndexedBuffer, kGuardedStorageBuffers> storage_{};
    std::array<IndexedBuffer, kGuardedUniformBuffers> uniforms_{};
};

}  // namespace cubetrace::gl
