#include "passes/host_gbuffer.h"

#include <string_view>
#include <vector>

#include <glm/gtc/type_ptr.hpp>

#include <cubetrace/error.h>

namespace cubetrace {

namespace {
constexpr unsigned kSsboMeshMaterials = 6;  // shaders/host_gbuffer.comp.glsl

/// What a texture's channels hold: read through a float sampler (normalized or float) or an
/// unsigned-integer one; a texture of the other kind reads undefined values.
enum class Channels { Float, UnsignedInteger };

void checkTexture(unsigned texture, std::string_view what, int width, int height, Channels channels) {
    CT_CHECK_AS(ErrorKind::Usage, texture != 0 && glIsTexture(texture)) << "HostFrame::" << what << ": not a texture";
    GLint target = 0, w = 0, h = 0;
    glGetTextureParameteriv(texture, GL_TEXTURE_TARGET, &target);
    CT_CHECK_AS(ErrorKind::Usage, target == GL_TEXTURE_2D) << "HostFrame::" << what << ": a 2D texture is needed";
    glGetTextureLevelParameteriv(texture, 0, GL_TEXTURE_WIDTH, &w);
    glGetTextureLevelParameteriv(texture, 0, GL_TEXTURE_HEIGHT, &h);
    CT_CHECK_AS(ErrorKind::Usage, w == width && h == height)
        << "HostFrame::" << what << " is " << w << "x" << h << ", the renderer's frame " << width << "x" << height;
    // The type of its first channel: a depth format reports it as its depth type.
    GLint type = GL_NONE;
    glGetTextureLevelParameteriv(texture, 0, GL_TEXTURE_RED_TYPE, &type);
    if (type == GL_NONE) glGetTextureLevelParameteriv(texture, 0, GL_TEXTURE_DEPTH_TYPE, &type);
    const bool ok = channels == Channels::UnsignedInteger
                        ? type == GL_UNSIGNED_INT
                        : type == GL_FLOAT || type == GL_UNSIGNED_NORMALIZED || type == GL_SIGNED_NORMALIZED;
    CT_CHECK_AS(ErrorKind::Usage, ok) << "HostFrame::" << what << ": "
                                      << (channels == Channels::UnsignedInteger ? "an unsigned-integer format (R8UI, R16UI, R32UI, ...) is needed"
                                                                                : "a float or normalized format is needed, not an integer one");
}
}  // namespace

HostGBufferPass::HostGBufferPass(const gl::ShaderSources& shaders)
    : program_(gl::buildProgram(shaders, {.label = "host gbuffer", .stages = {"host_gbuffer.comp.glsl"}})),
      nearest_("sampler:host gbuffer") {
    glSamplerParameteri(nearest_.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glSamplerParameteri(nearest_.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
}

void HostGBufferPass::run(const GpuScene& gpu, const HostFrame& frame, GBuffer& g) {
    checkTexture(frame.depthTexture, "depthTexture", g.width, g.height, Channels::Float);
    checkTexture(frame.normalTexture, "normalTexture", g.width, g.height, Channels::Float);
    checkTexture(frame.mirrorTexture, "mirrorTexture", g.width, g.height, Channels::UnsignedInteger);
    std::vector<std::uint32_t> materials;
    for (const Mesh& m : gpu.scene().meshes) materials.push_back(std::uint32_t(m.material));
    if (materials.empty()) materials.push_back(0);  // a buffer is never empty
    const std::size_t bytes = materials.size() * sizeof(std::uint32_t);
    if (meshMaterials_.size() != bytes) meshMaterials_ = gl::Buffer("host gbuffer mesh materials", bytes);
    meshMaterials_.upload(materials.data(), bytes);

    const glm::mat3 worldFromNormal =
        frame.normalSpace == HostFrame::NormalSpace::View ? glm::transpose(glm::mat3(frame.view)) : glm::mat3(1.0f);
    gpu.bind();
    glUseProgram(program_.id());
    glProgramUniformMatrix3fv(program_.id(), glGetUniformLocation(program_.id(), "uWorldFromNormal"), 1, GL_FALSE,
                              glm::value_ptr(worldFromNormal));
    glBindTextureUnit(1, frame.depthTexture);
    glBindTextureUnit(2, frame.normalTexture);
    glBindTextureUnit(3, frame.mirrorTexture);
    for (GLuint unit = 1; unit <= 3; ++unit) glBindSampler(unit, nearest_.id());
    glBindImageTexture(0, g.position.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
    glBindImageTexture(1, g.normal.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
    glBindImageTexture(2, g.ids.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RG32UI);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kSsboMeshMaterials, meshMaterials_.id());
    glDispatchCompute(GLuint((g.width + 7) / 8), GLuint((g.height + 7) / 8), 1);
    g.positionsFromDepth = true;
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_FRAMEBUFFER_BARRIER_BIT);
    for (GLuint unit = 1; unit <= 3; ++unit) glBindSampler(unit, 0);
}

}  // namespace cubetrace
