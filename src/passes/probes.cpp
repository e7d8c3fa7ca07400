#include "passes/probes.h"

#include <algorithm>
#include <limits>

#include <cubetrace/error.h>

namespace cubetrace {

std::vector<glm::vec3> defaultProbeCenters(const Scene& scene) {
    if (!scene.probes.empty()) return scene.probes;
    std::vector<glm::vec3> centers;
    for (const Mesh& mesh : scene.meshes)
        if (scene.isMirror(mesh)) centers.push_back(scene.worldBounds(mesh).center());
    return centers;
}

std::vector<Probe> makeProbes(const Scene& scene, const std::vector<glm::vec3>& centers, bool excludeAllMirrors) {
    std::vector<Probe> probes;
    for (const glm::vec3& c : centers) {
        Probe p{c, {}};
        for (std::size_t i = 0; i < scene.meshes.size(); ++i) {
            const Mesh& mesh = scene.meshes[i];
            if (!scene.isMirror(mesh)) continue;
            if (excludeAllMirrors || (scene.worldBounds(mesh).contains(c) && windingNumber(mesh, c) > 0.5f))
                p.excludedMeshes.push_back(i);
        }
        probes.push_back(std::move(p));
    }
    return probes;
}

ProbeBakePass::ProbeBakePass(const gl::ShaderSources& shaders)
    : program_(gl::buildProgram(shaders, {.label = "probe bake", .stages = {"probe_bake.vert.glsl", "probe_bake.frag.glsl"}})) {}

float probeFarPlane(const Bounds& sceneBounds, const std::vector<Probe>& probes) {
    // The diagonal of the box around the scene and the probes bounds every probe-to-point
    // distance, and stays put while probes move inside it (the viewer keeps its bakes then).
    Bounds b = sceneBounds;
    for (const Probe& p : probes) b.extend(p.center);
    return glm::length(b.extent()) * 1.01f + 1e-3f;
}

ProbeSet ProbeBakePass::makeTarget(const Scene& scene, std::vector<Probe> probes, int size) const {
    CT_CHECK(!probes.empty()) << "a probe set needs at least one probe";
    ProbeSet s;
    s.size = size;
    s.probes = std::move(probes);
    s.far = probeFarPlane(scene.worldBounds(), s.probes);
    s.near = s.far * kProbeNearFraction;
    const int layers = 6 * int(s.probes.size());
    const gl::TextureDesc cube{.target = GL_TEXTURE_CUBE_MAP_ARRAY, .width = size, .height = size, .layers = layers};
    auto withFormat = [&](GLenum format) {
        gl::TextureDesc d = cube;
        d.format = format;
        return d;
    };
    s.radiance = gl::Texture("probes:radiance", withFormat(GL_RGBA16F));
    s.distance = gl::Texture("probes:distance", withFormat(GL_R32F));
    s.normal = gl::Texture("probes:normal", withFormat(GL_RGBA16F));
    s.depth = gl::Texture("probes:depth", withFormat(GL_DEPTH_COMPONENT32F));
    s.distanceLayers = gl::Texture::view("probes:distance as 2D array", s.distance, GL_TEXTURE_2D_ARRAY);
    s.normalLayers = gl::Texture::view("probes:normal as 2D array", s.normal, GL_TEXTURE_2D_ARRAY);
    s.framebuffer = gl::Framebuffer("probes");
    const GLuint fb = s.framebuffer.id();
    // Attaching a whole cube map array makes the framebuffer layered: gl_Layer selects the face.
    glNamedFramebufferTexture(fb, GL_COLOR_ATTACHMENT0, s.radiance.id(), 0);
    glNamedFramebufferTexture(fb, GL_COLOR_ATTACHMENT1, s.distance.id(), 0);
    glNamedFramebufferTexture(fb, GL_COLOR_ATTACHMENT2, s.normal.id(), 0);
    glNamedFramebufferTexture(fb, GL_DEPTH_ATTACHMENT, s.depth.id(), 0);
    const GLenum buffers[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
    glNamedFramebufferDrawBuffers(fb, 3, buffers);
    CT_CHECK(glCheckNamedFramebufferStatus(fb, GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE) << "probe framebuffer incomplete";
    return s;
}

void ProbeBakePass::run(const GpuScene& scene, ProbeSet& s, const std::vector<bool>* only) const {
    CT_CHECK(!only || only->size() == s.probes.size()) << "one flag per probe: " << only->size() << " for " << s.probes.size();
    const float inf = std::numeric_limits<float>::infinity();
    const float zero[4] = {0, 0, 0, 0};
    const float one = 1.0f;
    // A probe's six faces are layers 6 i .. 6 i + 5 of every array.
    auto clearProbe = [&](std::size_t i) {
        const GLint z = GLint(6 * i);
        glClearTexSubImage(s.radiance.id(), 0, 0, 0, z, s.size, s.size, 6, GL_RGBA, GL_FLOAT, zero);
        glClearTexSubImage(s.distance.id(), 0, 0, 0, z, s.size, s.size, 6, GL_RED, GL_FLOAT, &inf);
        glClearTexSubImage(s.normal.id(), 0, 0, 0, z, s.size, s.size, 6, GL_RGBA, GL_FLOAT, zero);
        glClearTexSubImage(s.depth.id(), 0, 0, 0, z, s.size, s.size, 6, GL_DEPTH_COMPONENT, GL_FLOAT, &one);
    };
    if (!only) {
        glClearTexImage(s.radiance.id(), 0, GL_RGBA, GL_FLOAT, zero);
        glClearTexImage(s.distance.id(), 0, GL_RED, GL_FLOAT, &inf);
        glClearTexImage(s.normal.id(), 0, GL_RGBA, GL_FLOAT, zero);
        glClearTexImage(s.depth.id(), 0, GL_DEPTH_COMPONENT, GL_FLOAT, &one);
    } else {
        for (std::size_t i = 0; i < s.probes.size(); ++i)
            if ((*only)[i]) clearProbe(i);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, s.framebuffer.id());
    glViewport(0, 0, s.size, s.size);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_CULL_FACE);
    const GLuint prog = program_.id();
    glUseProgram(prog);
    glProgramUniform1f(prog, glGetUniformLocation(prog, "uNear"), s.near);
    glProgramUniform1f(prog, glGetUniformLocation(prog, "uFar"), s.far);
    for (std::size_t i = 0; i < s.probes.size(); ++i) {
        if (only && !(*only)[i]) continue;
        const Probe& p = s.probes[i];
        glProgramUniform3fv(prog, glGetUniformLocation(prog, "uProbeCenter"), 1, &p.center.x);
        glProgramUniform1i(prog, glGetUniformLocation(prog, "uProbeIndex"), GLint(i));
        scene.draw(prog, [&](std::size_t mesh) {
            return std::find(p.excludedMeshes.begin(), p.excludedMeshes.end(), mesh) == p.excludedMeshes.end();
        }, 6);
    }
    glDisable(GL_DEPTH_TEST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

std::vector<float> ProbeBakePass::readDistance(const ProbeSet& s, int probe, int face) {
    std::vector<float> out(std::size_t(s.size) * std::size_t(s.size));
    glGetTextureSubImage(s.distance.id(), 0, 0, 0, probe * 6 + face, s.size, s.size, 1, GL_RED, GL_FLOAT,
                         GLsizei(out.size() * sizeof(float)), out.data());
    return out;
}

}  // namespace cubetrace
