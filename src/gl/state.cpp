#include "gl/state.h"

namespace cubetrace::gl {

namespace {
GLint integer(GLenum name) {
    GLint v = 0;
    glGetIntegerv(name, &v);
    return v;
}

void setCap(GLenum cap, bool on) {
    if (on)
        glEnable(cap);
    else
        glDisable(cap);
}

void setCap(GLenum cap, GLuint index, bool on) {
    if (on)
        glEnablei(cap, index);
    else
        glDisablei(cap, index);
}

// A name the host had bound may be gone by the end (resize deletes the reflection targets and
// their framebuffer, materialsChanged a buffer): binding it again would be an error, and 0 is
// what the host would have after the deletion anyway.
GLuint alive(GLint name, GLboolean (*is)(GLuint)) { return name != 0 && is(GLuint(name)) ? GLuint(name) : 0u; }
GLboolean isTexture(GLuint n) { return glIsTexture(n); }
GLboolean isFramebuffer(GLuint n) { return glIsFramebuffer(n); }
GLboolean isBuffer(GLuint n) { return glIsBuffer(n); }
GLboolean isSampler(GLuint n) { return glIsSampler(n); }
GLboolean isVertexArray(GLuint n) { return glIsVertexArray(n); }

}  // namespace

template <std::size_t N>
void StateGuard::saveIndexed(std::array<IndexedBuffer, N>& out, GLenum binding, GLenum start, GLenum size) {
    for (std::size_t i = 0; i < N; ++i) {
        glGetIntegeri_v(binding, GLuint(i), &out[i].buffer);
        glGetInteger64i_v(start, GLuint(i), &out[i].start);
        glGetInteger64i_v(size, GLuint(i), &out[i].size);
    }
}

template <std::size_t N>
void StateGuard::restoreIndexed(const std::array<IndexedBuffer, N>& saved, GLenum target) {
    for (std::size_t i = 0; i < N; ++i) {
        const IndexedBuffer& b = saved[i];
        // A range of size 0 is how GL reports a whole-buffer binding (glBindBufferBase).
        const GLuint buffer = alive(b.buffer, isBuffer);
        if (buffer != 0 && b.size > 0)
            glBindBufferRange(target, GLuint(i), buffer, GLintptr(b.start), GLsizeiptr(b.size));
        else
            glBindBufferBase(target, GLuint(i), buffer);
    }
}

StateGuard::StateGuard() {
    for (std::size_t i = 0; i < std::size(kCaps); ++i) caps_[i] = glIsEnabled(kCaps[i]);
    drawFramebuffer_ = integer(GL_DRAW_FRAMEBUFFER_BINDING);
    readFramebuffer_ = integer(GL_READ_FRAMEBUFFER_BINDING);
    program_ = integer(GL_CURRENT_PROGRAM);
    vertexArray_ = integer(GL_VERTEX_ARRAY_BINDING);
    activeTexture_ = integer(GL_ACTIVE_TEXTURE);
    for (int i = 0; i < kDrawBuffers; ++i) {
        DrawBuffer& d = drawBuffers_[std::size_t(i)];
        d.blend = glIsEnabledi(GL_BLEND, GLuint(i));
        glGetBooleani_v(GL_COLOR_WRITEMASK, GLuint(i), d.colorMask);
    }
    for (int i = 0; i < kViewports; ++i) {
        ViewportIndex& v = viewports_[std::size_t(i)];
        glGetFloati_v(GL_VIEWPORT, GLuint(i), v.viewport);
        glGetIntegeri_v(GL_SCISSOR_BOX, GLuint(i), v.scissor);
        v.scissorTest = glIsEnabledi(GL_SCISSOR_TEST, GLuint(i));
        glGetDoublei_v(GL_DEPTH_RANGE, GLuint(i), v.depthRange);
    }
    depthFunc_ = integer(GL_DEPTH_FUNC);
    cullFace_ = integer(GL_CULL_FACE_MODE);
    frontFace_ = integer(GL_FRONT_FACE);
    glGetIntegerv(GL_POLYGON_MODE, polygonMode_);
    clipOrigin_ = integer(GL_CLIP_ORIGIN);
    clipDepth_ = integer(GL_CLIP_DEPTH_MODE);
    glGetBooleanv(GL_DEPTH_WRITEMASK, &depthMask_);
    stencil_[0] = {integer(GL_STENCIL_FUNC),       integer(GL_STENCIL_REF),
                   integer(GL_STENCIL_VALUE_MASK), integer(GL_STENCIL_WRITEMASK),
                   integer(GL_STENCIL_FAIL),       integer(GL_STENCIL_PASS_DEPTH_FAIL),
                   integer(GL_STENCIL_PASS_DEPTH_PASS)};
    stencil_[1] = {integer(GL_STENCIL_BACK_FUNC),       integer(GL_STENCIL_BACK_REF),
                   integer(GL_STENCIL_BACK_VALUE_MASK), integer(GL_STENCIL_BACK_WRITEMASK),
                   integer(GL_STENCIL_BACK_FAIL),       integer(GL_STENCIL_BACK_PASS_DEPTH_FAIL),
                   integer(GL_STENCIL_BACK_PASS_DEPTH_PASS)};
    for (std::size_t i = 0; i < std::size(kPixelStore); ++i) pixelStore_[i] = integer(kPixelStore[i].first);
    arrayBuffer_ = integer(GL_ARRAY_BUFFER_BINDING);
    dispatchIndirect_ = integer(GL_DISPATCH_INDIRECT_BUFFER_BINDING);
    drawIndirect_ = integer(GL_DRAW_INDIRECT_BUFFER_BINDING);
    pixelPack_ = integer(GL_PIXEL_PACK_BUFFER_BINDING);
    pixelUnpack_ = integer(GL_PIXEL_UNPACK_BUFFER_BINDING);
    queryBuffer_ = integer(GL_QUERY_BUFFER_BINDING);
    storageBuffer_ = integer(GL_SHADER_STORAGE_BUFFER_BINDING);
    uniformBuffer_ = integer(GL_UNIFORM_BUFFER_BINDING);
    for (int u = 0; u < kGuardedTextureUnits; ++u) {
        glActiveTexture(GLenum(GL_TEXTURE0 + u));
        units_[std::size_t(u)] = {integer(GL_TEXTURE_BINDING_2D),   integer(GL_TEXTURE_BINDING_2D_ARRAY),
                                  integer(GL_TEXTURE_BINDING_CUBE_MAP), integer(GL_TEXTURE_BINDING_CUBE_MAP_ARRAY),
                                  integer(GL_TEXTURE_BINDING_3D),   integer(GL_SAMPLER_BINDING)};
    }
    for (int i = 0; i < kGuardedImageUnits; ++i) {
        ImageUnit& m = images_[std::size_t(i)];
        glGetIntegeri_v(GL_IMAGE_BINDING_NAME, GLuint(i), &m.name);
        glGetIntegeri_v(GL_IMAGE_BINDING_LEVEL, GLuint(i), &m.level);
        glGetIntegeri_v(GL_IMAGE_BINDING_LAYERED, GLuint(i), &m.layered);
        glGetIntegeri_v(GL_IMAGE_BINDING_LAYER, GLuint(i), &m.layer);
        glGetIntegeri_v(GL_IMAGE_BINDING_ACCESS, GLuint(i), &m.access);
        glGetIntegeri_v(GL_IMAGE_BINDING_FORMAT, GLuint(i), &m.format);
    }
    saveIndexed(storage_, GL_SHADER_STORAGE_BUFFER_BINDING, GL_SHADER_STORAGE_BUFFER_START, GL_SHADER_STORAGE_BUFFER_SIZE);
    saveIndexed(uniforms_, GL_UNIFORM_BUFFER_BINDING, GL_UNIFORM_BUFFER_START, GL_UNIFORM_BUFFER_SIZE);

    // What the passes assume and do not set themselves: GL's defaults, but seamless cube map
    // filtering (the probes' radiance is filtered across face edges).
    for (GLenum cap : kCaps) setCap(cap, cap == GL_TEXTURE_CUBE_MAP_SEAMLESS || cap == GL_MULTISAMPLE || cap == GL_DITHER);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glStencilFunc(GL_ALWAYS, 0, ~0u);
    glStencilMask(~0u);
    glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
    glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
    glFrontFace(GL_CCW);
    glCullFace(GL_BACK);
    glClipControl(GL_LOWER_LEFT, GL_NEGATIVE_ONE_TO_ONE);
    glDepthRange(0.0, 1.0);
    for (const auto& [name, value] : kPixelStore) glPixelStorei(name, value);
    glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);  // reads and uploads go to and from client memory
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
    // With a query buffer bound, a query result's pointer is an offset into it: the probe bake's
    // sample count read nothing, and no layer past the first was peeled.
    glBindBuffer(GL_QUERY_BUFFER, 0);
    // A sampler object the host left on a unit overrides the filtering (and so the
    // completeness) of the textures the passes bind there.
    glBindSamplers(0, kGuardedTextureUnits, nullptr);
    glActiveTexture(GL_TEXTURE0);
}

StateGuard::~StateGuard() {
    for (std::size_t i = 0; i < std::size(kCaps); ++i) setCap(kCaps[i], caps_[i] == GL_TRUE);
    for (int i = 0; i < kDrawBuffers; ++i) {
        const DrawBuffer& d = drawBuffers_[std::size_t(i)];
        setCap(GL_BLEND, GLuint(i), d.blend == GL_TRUE);
        glColorMaski(GLuint(i), d.colorMask[0], d.colorMask[1], d.colorMask[2], d.colorMask[3]);
    }
    for (int i = 0; i < kViewports; ++i) {
        const ViewportIndex& v = viewports_[std::size_t(i)];
        glViewportIndexedfv(GLuint(i), v.viewport);
        glScissorIndexedv(GLuint(i), v.scissor);
        setCap(GL_SCISSOR_TEST, GLuint(i), v.scissorTest == GL_TRUE);
        glDepthRangeIndexed(GLuint(i), v.depthRange[0], v.depthRange[1]);
    }
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, alive(drawFramebuffer_, isFramebuffer));
    glBindFramebuffer(GL_READ_FRAMEBUFFER, alive(readFramebuffer_, isFramebuffer));
    // A program the host deleted while it was current stays in use only until another one
    // is: by now GL has deleted it, and 0 is what the host would have.
    glUseProgram(program_ != 0 && glIsProgram(GLuint(program_)) ? GLuint(program_) : 0u);
    glBindVertexArray(alive(vertexArray_, isVertexArray));
    glDepthFunc(GLenum(depthFunc_));
    glCullFace(GLenum(cullFace_));
    glFrontFace(GLenum(frontFace_));
    glPolygonMode(GL_FRONT_AND_BACK, GLenum(polygonMode_[0]));
    glClipControl(GLenum(clipOrigin_), GLenum(clipDepth_));
    glDepthMask(depthMask_);
    for (int f = 0; f < 2; ++f) {
        const Stencil& st = stencil_[std::size_t(f)];
        const GLenum face = f == 0 ? GL_FRONT : GL_BACK;
        glStencilFuncSeparate(face, GLenum(st.func), st.ref, GLuint(st.valueMask));
        glStencilMaskSeparate(face, GLuint(st.writeMask));
        glStencilOpSeparate(face, GLenum(st.fail), GLenum(st.depthFail), GLenum(st.pass));
    }
    for (std::size_t i = 0; i < std::size(kPixelStore); ++i) glPixelStorei(kPixelStore[i].first, pixelStore_[i]);
    for (int u = 0; u < kGuardedTextureUnits; ++u) {
        const TextureUnit& t = units_[std::size_t(u)];
        glActiveTexture(GLenum(GL_TEXTURE0 + u));
        glBindTexture(GL_TEXTURE_2D, alive(t.texture2d, isTexture));
        glBindTexture(GL_TEXTURE_2D_ARRAY, alive(t.texture2dArray, isTexture));
        glBindTexture(GL_TEXTURE_CUBE_MAP, alive(t.textureCube, isTexture));
        glBindTexture(GL_TEXTURE_CUBE_MAP_ARRAY, alive(t.textureCubeArray, isTexture));
        glBindTexture(GL_TEXTURE_3D, alive(t.texture3d, isTexture));
        glBindSampler(GLuint(u), alive(t.sampler, isSampler));
    }
    glActiveTexture(GLenum(activeTexture_));
    for (int i = 0; i < kGuardedImageUnits; ++i) {
        const ImageUnit& m = images_[std::size_t(i)];
        glBindImageTexture(GLuint(i), alive(m.name, isTexture), m.level, GLboolean(m.layered), m.layer, GLenum(m.access), GLenum(m.format));
    }
    restoreIndexed(storage_, GL_SHADER_STORAGE_BUFFER);
    restoreIndexed(uniforms_, GL_UNIFORM_BUFFER);
    // The generic binding points last: glBindBufferBase / Range set them too.
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, alive(storageBuffer_, isBuffer));
    glBindBuffer(GL_UNIFORM_BUFFER, alive(uniformBuffer_, isBuffer));
    glBindBuffer(GL_ARRAY_BUFFER, alive(arrayBuffer_, isBuffer));
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, alive(dispatchIndirect_, isBuffer));
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, alive(drawIndirect_, isBuffer));
    glBindBuffer(GL_PIXEL_PACK_BUFFER, alive(pixelPack_, isBuffer));
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, alive(pixelUnpack_, isBuffer));
    glBindBuffer(GL_QUERY_BUFFER, alive(queryBuffer_, isBuffer));
}

}  // namespace cubetrace::gl
