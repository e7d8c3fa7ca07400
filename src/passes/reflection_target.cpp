#include "passes/reflection_target.h"

#include <cubetrace/error.h>

namespace cubetrace {

ReflectionTarget makeReflectionTarget(int width, int height) {
    ReflectionTarget t;
    t.width = width;
    t.height = height;
    t.color = gl::Texture("reflection:color", {.format = GL_RGBA16F, .width = width, .height = height});
    t.hit = gl::Texture("reflection:hit", {.format = GL_RGBA32F, .width = width, .height = height});
    t.framebuffer = gl::Framebuffer("reflection");
    glNamedFramebufferTexture(t.framebuffer.id(), GL_COLOR_ATTACHMENT0, t.color.id(), 0);
    glNamedFramebufferTexture(t.framebuffer.id(), GL_COLOR_ATTACHMENT1, t.hit.id(), 0);
    t.info = gl::Texture("reflection:info", {.format = GL_RGBA32UI, .width = width, .height = height});
    glNamedFramebufferTexture(t.framebuffer.id(), GL_COLOR_ATTACHMENT2, t.info.id(), 0);
    t.stencil = gl::Texture("reflection:stencil", {.format = GL_STENCIL_INDEX8, .width = width, .height = height});
    glNamedFramebufferTexture(t.framebuffer.id(), GL_STENCIL_ATTACHMENT, t.stencil.id(), 0);
    const GLenum buffers[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
    glNamedFramebufferDrawBuffers(t.framebuffer.id(), 3, buffers);
    CT_CHECK(glCheckNamedFramebufferStatus(t.framebuffer.id(), GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE)
        << "reflection framebuffer incomplete";
    return t;
}

}  // namespace cubetrace
