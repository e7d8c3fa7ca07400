#include "passes/gbuffer.h"

#include <algorithm>

#include <cubetrace/error.h>

namespace cubetrace {

std::size_t GBufferData::mirrorPixels() const {
    return std::size_t(std::count_if(normal.begin(), normal.end(), [](const glm::vec4& n) { return n.w > 0.5f; }));
}

GBufferPass::GBufferPass(const gl::ShaderSources& shaders)
    : program_(gl::buildProgram(shaders, {.label = "gbuffer", .stages = {"gbuffer.vert.glsl", "gbuffer.frag.glsl"}})) {}

GBuffer GBufferPass::makeTarget(int width, int height) const {
    GBuffer g;
    g.width = width;
    g.height = height;
    g.position = gl::Texture("gbuffer:position", {.format = GL_RGBA32F, .width = width, .height = height});
    g.normal = gl::Texture("gbuffer:normal", {.format = GL_RGBA32F, .width = width, .height = height});
    g.albedo = gl::Texture("gbuffer:albedo", {.format = GL_RGBA16F, .width = width, .height = height});
    g.ids = gl::Texture("gbuffer:ids", {.format = GL_RG32UI, .width = width, .height = height});
    g.depth = gl::Texture("gbuffer:depth", {.format = GL_DEPTH_COMPONENT32F, .width = width, .height = height});
    g.framebuffer = gl::Framebuffer("gbuffer");
    const GLuint fb = g.framebuffer.id();
    glNamedFramebufferTexture(fb, GL_COLOR_ATTACHMENT0, g.position.id(), 0);
    glNamedFramebufferTexture(fb, GL_COLOR_ATTACHMENT1, g.normal.id(), 0);
    glNamedFramebufferTexture(fb, GL_COLOR_ATTACHMENT2, g.albedo.id(), 0);
    glNamedFramebufferTexture(fb, GL_COLOR_ATTACHMENT3, g.ids.id(), 0);
    glNamedFramebufferTexture(fb, GL_DEPTH_ATTACHMENT, g.depth.id(), 0);
    const GLenum buffers[4] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2, GL_COLOR_ATTACHMENT3};
    glNamedFramebufferDrawBuffers(fb, 4, buffers);
    CT_CHECK(glCheckNamedFramebufferStatus(fb, GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE) << "G-buffer incomplete";
    return g;
}

void GBufferPass::run(const GpuScene& scene, GBuffer& g) const {
    g.positionsFromDepth = false;
    const GLuint fb = g.framebuffer.id();
    const float zero[4] = {0, 0, 0, 0};
    const GLuint zeroIds[4] = {0, 0, 0, 0};
    const float one = 1.0f;
    glClearNamedFramebufferfv(fb, GL_COLOR, 0, zero);
    glClearNamedFramebufferfv(fb, GL_COLOR, 1, zero);
    glClearNamedFramebufferfv(fb, GL_COLOR, 2, zero);
    glClearNamedFramebufferuiv(fb, GL_COLOR, 3, zeroIds);
    glClearNamedFramebufferfv(fb, GL_DEPTH, 0, &one);
    glBindFramebuffer(GL_FRAMEBUFFER, fb);
    glViewport(0, 0, g.width, g.height);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_CULL_FACE);  // rooms are seen from inside, panels from both sides
    glUseProgram(program_.id());
    scene.draw(program_.id(), [](std::size_t) { return true; });
    glDisable(GL_DEPTH_TEST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

GBufferData GBufferPass::read(const GBuffer& g) {
    GBufferData d;
    d.width = g.width;
    d.height = g.height;
    const std::size_t n = std::size_t(g.width) * std::size_t(g.height);
    d.position.resize(n);
    d.normal.resize(n);
    d.ids.resize(n);
    glGetTextureImage(g.position.id(), 0, GL_RGBA, GL_FLOAT, GLsizei(n * sizeof(glm::vec4)), d.position.data());
    glGetTextureImage(g.normal.id(), 0, GL_RGBA, GL_FLOAT, GLsizei(n * sizeof(glm::vec4)), d.normal.data());
    glGetTextureImage(g.ids.id(), 0, GL_RG_INTEGER, GL_UNSIGNED_INT, GLsizei(n * sizeof(glm::uvec2)), d.ids.data());
    return d;
}

}  // namespace cubetrace
