#include "passes/compose.h"

#include <cstring>

#include <cubetrace/error.h>

namespace cubetrace {

ComposePass::ComposePass(const gl::ShaderSources& shaders)
    : program_(gl::buildProgram(shaders, {.label = "compose", .stages = {"fullscreen.vert.glsl", "compose.frag.glsl"}})),
      emptyVao_("compose fullscreen") {}

ComposeTarget ComposePass::makeTarget(int width, int height) const {
    ComposeTarget t;
    t.width = width;
    t.height = height;
    t.color = gl::Texture("compose:color", {.format = GL_RGBA8, .width = width, .height = height});
    t.framebuffer = gl::Framebuffer("compose");
    glNamedFramebufferTexture(t.framebuffer.id(), GL_COLOR_ATTACHMENT0, t.color.id(), 0);
    CT_CHECK(glCheckNamedFramebufferStatus(t.framebuffer.id(), GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE)
        << "compose framebuffer incomplete";
    return t;
}

void ComposePass::run(const GpuScene& scene, const GBuffer& g, const ReflectionTarget& reflection, ComposeTarget& t) const {
    glBindFramebuffer(GL_FRAMEBUFFER, t.framebuffer.id());
    glViewport(0, 0, t.width, t.height);
    scene.bind();
    glUseProgram(program_.id());
    glBindTextureUnit(1, g.position.id());
    glBindTextureUnit(2, g.normal.id());
    glBindTextureUnit(3, g.albedo.id());
    glBindTextureUnit(4, g.ids.id());
    glBindTextureUnit(5, reflection.color.id());
    glBindVertexArray(emptyVao_.id());
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

std::vector<std::uint8_t> ComposePass::readTopDown(const ComposeTarget& t) {
    const std::size_t row = std::size_t(t.width) * 4;
    std::vector<std::uint8_t> bottomUp(row * std::size_t(t.height)), out(bottomUp.size());
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(t.color.id(), 0, GL_RGBA, GL_UNSIGNED_BYTE, GLsizei(bottomUp.size()), bottomUp.data());
    for (int y = 0; y < t.height; ++y)
        std::memcpy(out.data() + std::size_t(y) * row, bottomUp.data() + std::size_t(t.height - 1 - y) * row, row);
    return out;
}

}  // namespace cubetrace
