#include "methods/parallax.h"

#include <cubetrace/error.h>

namespace cubetrace {

ParallaxMethod::ParallaxMethod(const gl::ShaderSources& shaders, const Scene& scene, const ParallaxOptions& options)
    : options_(options),
      program_(gl::buildProgram(shaders, {.label = "parallax", .stages = {"fullscreen.vert.glsl", "parallax.frag.glsl"}})),
      emptyVao_("parallax fullscreen"),
      linear_("sampler:parallax radiance"),
      nearest_("sampler:parallax distance"),
      box_(options.box ? *options.box : scene.worldBounds()) {
    CT_CHECK_AS(ErrorKind::Usage, !options.box || glm::all(glm::lessThanEqual(options.box->min, options.box->max)))
        << "parallax: proxy box min must not exceed max";
    glSamplerParameteri(linear_.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glSamplerParameteri(linear_.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glSamplerParameteri(nearest_.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glSamplerParameteri(nearest_.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
}

void ParallaxMethod::trace(const FrameInputs& in, ReflectionTarget& target) {
    const ProbeSet& probes = *in.probes;
    const GLuint p = program_.id();
    glBindFramebuffer(GL_FRAMEBUFFER, target.framebuffer.id());
    glViewport(0, 0, target.width, target.height);
    in.scene.bind();
    glUseProgram(p);
    glBindTextureUnit(1, in.gbuffer.position.id());
    glBindTextureUnit(2, in.gbuffer.normal.id());
    glBindTextureUnit(3, probes.radiance.id());
    glBindTextureUnit(4, probes.distance.id());
    glBindSampler(1, 0);
    glBindSampler(2, 0);
    glBindSampler(3, linear_.id());
    glBindSampler(4, nearest_.id());
    // One probe for the whole image, as envmap: the first (the mirror's own in one-mirror scenes).
    glProgramUniform1i(p, glGetUniformLocation(p, "uProbe"), 0);
    glProgramUniform3fv(p, glGetUniformLocation(p, "uProbeCenter"), 1, &probes.probes[0].center.x);
    glProgramUniform3fv(p, glGetUniformLocation(p, "uBoxMin"), 1, &box_.min.x);
    glProgramUniform3fv(p, glGetUniformLocation(p, "uBoxMax"), 1, &box_.max.x);
    glBindVertexArray(emptyVao_.id());
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindSampler(3, 0);
    glBindSampler(4, 0);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

}  // namespace cubetrace
