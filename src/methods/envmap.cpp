#include "methods/envmap.h"

namespace cubetrace {

EnvmapMethod::EnvmapMethod(const gl::ShaderSources& shaders)
    : program_(gl::buildProgram(shaders, {.label = "envmap", .stages = {"fullscreen.vert.glsl", "envmap.frag.glsl"}})),
      emptyVao_("envmap fullscreen"),
      linear_("sampler:probe radiance"),
      nearest_("sampler:probe distance") {
    // Seamless filtering across cube faces is global state in GL 4.5; the renderer enables it.
    glSamplerParameteri(linear_.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glSamplerParameteri(linear_.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glSamplerParameteri(nearest_.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glSamplerParameteri(nearest_.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
}

void EnvmapMethod::trace(const FrameInputs& in, ReflectionTarget& target) {
    const ProbeSet& probes = *in.probes;
    glBindFramebuffer(GL_FRAMEBUFFER, target.framebuffer.id());
    glViewport(0, 0, target.width, target.height);
    in.scene.bind();
    glUseProgram(program_.id());
    glBindTextureUnit(1, in.gbuffer.position.id());
    glBindTextureUnit(2, in.gbuffer.normal.id());
    glBindTextureUnit(3, probes.radiance.id());
    glBindTextureUnit(4, probes.distance.id());
    glBindSampler(3, linear_.id());
    glBindSampler(4, nearest_.id());
    // One probe for the whole image: the first (the mirror's own, for one-mirror scenes).
    glProgramUniform1i(program_.id(), glGetUniformLocation(program_.id(), "uProbe"), 0);
    glProgramUniform3fv(program_.id(), glGetUniformLocation(program_.id(), "uProbeCenter"), 1, &probes.probes[0].center.x);
    glBindVertexArray(emptyVao_.id());
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindSampler(3, 0);
    glBindSampler(4, 0);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

}  // namespace cubetrace
