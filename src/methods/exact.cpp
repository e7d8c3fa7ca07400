#include "methods/exact.h"

#include <algorithm>
#include <string>

#include <cubetrace/error.h>

namespace cubetrace {

SurfaceTextures::SurfaceTextures(const Scene& scene) {
    int width = 1, height = 1;
    for (const Texture& t : scene.textures) {
        width = std::max(width, t.width);
        height = std::max(height, t.height);
    }
    GLint maxSize = 0, maxLayers = 0;
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxSize);
    glGetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &maxLayers);
    for (const Texture& t : scene.textures)
        CT_CHECK_AS(ErrorKind::Input, t.width <= maxSize && t.height <= maxSize)
            << "scene '" << scene.name << "': texture '" << t.name << "' is " << t.width << "x" << t.height
            << ", more than this GL's GL_MAX_TEXTURE_SIZE " << maxSize << "; scale it down";
    CT_CHECK_AS(ErrorKind::Input, GLint(scene.textures.size()) <= maxLayers)
        << "scene '" << scene.name << "': " << scene.textures.size() << " textures, more than this GL's "
        << "GL_MAX_ARRAY_TEXTURE_LAYERS " << maxLayers << "; merge some";

    // One level: ray hits have no pixel footprint to pick a mip level from, and the reference
    // samples level 0 too. A layer per texture (at least one, so the sampler is complete).
    array_ = gl::Texture("surface textures", {.target = GL_TEXTURE_2D_ARRAY, .format = GL_SRGB8_ALPHA8, .width = width,
                                              .height = height, .layers = std::max<int>(1, int(scene.textures.size()))});
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    for (std::size_t i = 0; i < scene.textures.size(); ++i) {
        const Texture& t = scene.textures[i];
        // Row 0 (the image's top row, uv v = 0) at t = 0, as GpuScene uploads it.
        glTextureSubImage3D(array_.id(), 0, 0, 0, GLint(i), t.width, t.height, 1, GL_RGBA, GL_UNSIGNED_BYTE, t.rgba.data());
    }

    std::vector<glm::ivec4> info;
    info.reserve(scene.materials.size());
    for (const Material& m : scene.materials) {
        if (m.texture < 0) {
            info.emplace_back(-1, 0, 0, 0);
        } else {
            const Texture& t = scene.textures[std::size_t(m.texture)];
            info.emplace_back(m.texture, t.width, t.height, 0);
        }
    }
    info_ = gl::Buffer("surface texture info", info.size() * sizeof(glm::ivec4), info.data(), 0);
}

void SurfaceTextures::bind() const {
    glBindTextureUnit(binding::kTexSurfaceTextures, array_.id());
    glBindSampler(binding::kTexSurfaceTextures, 0);  // texelFetch only; the texture's own state keeps it complete
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, binding::kSsboSurfaceTextures, info_.id());
}

ExactMethod::ExactMethod(const gl::ShaderSources& shaders, const ExactOptions& options)
    : program_(gl::buildProgram(shaders, {.label = "exact",
                                          .stages = {"exact.comp.glsl"},
                                          .defines = bvhDefines()})),
      options_(options) {
    setBounces(options.bounces);
}

void ExactMethod::setBounces(int bounces) {
    CT_CHECK_AS(ErrorKind::Usage, bounces >= 1) << "exact: bounces " << bounces << " must be at least 1 (the mirror seen)";
    options_.bounces = bounces;
}

ExactMethod::SceneKey ExactMethod::keyOf(const Scene& scene) {
    return {&scene, scene.name, scene.meshes.size(), scene.triangleCount(), scene.materials.size()};
}

void ExactMethod::prepare(const Scene& scene) {
    prepared_.reset();
    bvh_.reset();  // free the old buffers before the new ones take their memory
    bvh_.emplace(scene, gatherTriangles(scene), "exact bvh");
    textures_ = SurfaceTextures(scene);
    prepared_ = keyOf(scene);
}

void ExactMethod::meshesChanged(const Scene& scene, const std::vector<std::size_t>& meshes) {
    (void)meshes;  // one BVH over everything: rebuilt; the textures stay
    if (!bvh_ || !prepared_ || *prepared_ != keyOf(scene)) return prepare(scene);  // another scene: all anew
    bvh_->rebuild(scene, {gatherTriangles(scene)}, {true});
    prepared_ = keyOf(scene);
}

void ExactMethod::trace(const FrameInputs& in, ReflectionTarget& target) {
    if (!prepared_ || *prepared_ != keyOf(in.scene.scene())) prepare(in.scene.scene());
    CT_CHECK(in.gbuffer.width == target.width && in.gbuffer.height == target.height)
        << "exact: G-buffer " << in.gbuffer.width << "x" << in.gbuffer.height << " but reflection target "
        << target.width << "x" << target.height;

    in.scene.bind();  // lighting and camera blocks, materials buffer
    bvh_->bind();
    textures_.bind();
    const GLuint p = program_.id();
    glUseProgram(p);
    glProgramUniform1i(p, glGetUniformLocation(p, "uBounces"), options_.bounces);
    glBindTextureUnit(1, in.gbuffer.position.id());
    glBindTextureUnit(2, in.gbuffer.normal.id());
    glBindSampler(1, 0);
    glBindSampler(2, 0);
    glBindImageTexture(0, target.color.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA16F);
    glBindImageTexture(1, target.hit.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
    glBindImageTexture(2, target.info.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32UI);
    glDispatchCompute(GLuint((target.width + 7) / 8), GLuint((target.height + 7) / 8), 1);
    // Later passes sample the results (compose), read them back (tests, captures) or clear
    // them as framebuffer attachments (the next frame).
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT | GL_FRAMEBUFFER_BARRIER_BIT |
                    GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
}

}  // namespace cubetrace
