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

ProbeSet ProbeBakePass::makeTarget(const Scene& scene, std::vector<Probe> probes, int size) const {
    CT_CHECK(!probes.empty()) << "a probe set needs at least one probe";
    ProbeSet s;
    s.size = size;
    s.probes = std::move(probes);
    // Far plane past the farthest scene point from any probe; near plane 1e-5 of it, so geometry
    // that close to a probe centre is the only thing clipped.
    const Bounds b = scene.worldBounds();
    float far = 0.0f;
    for (const Probe& p : s.probes)
        for (int corner = 0; corner < 8; ++corner) {
            const glm::vec3 q((corner & 1) ? b.max.x : b.min.x, (corner & 2) ? b.max.y : b.min.y, (corner & 4) ? b.max.z : b.min.z);
            far = std::max(far, glm::length(q - p.center));
        }
    s.far = far * 1.01f + 1e-3f;
    s.near = s.far * 1e-5f;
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

void ProbeBakePass::run(const GpuScene& scene, ProbeSet& s) const {
    const float inf = std::numeric_limits<float>::infinity();
    const float zero[4] = {0, 0, 0, 0};
    const float one = 1.0f;
    glClearTexImage(s.radiance.id(), 0, GL_RGBA, GL_FLOAT, zero);
    glClearTexImage(s.distance.id(), 0, GL_RED, GL_FLOAT, &inf);
    glClearTexImage(s.normal.id(), 0, GL_RGBA, GL_FLOAT, zero);
    glClearTexImage(s.depth.id(), 0, GL_DEPTH_COMPONENT, GL_FLOAT, &one);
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
