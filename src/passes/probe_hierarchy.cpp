#include "passes/probe_hierarchy.h"

#include <bit>

#include <cubetrace/error.h>

namespace cubetrace {

ProbeHierarchyPass::ProbeHierarchyPass(const gl::ShaderSources& shaders)
    : base_(gl::buildProgram(shaders, {.label = "hierarchy base", .stages = {"probe_hierarchy_base.comp.glsl"}})),
      reduce_(gl::buildProgram(shaders, {.label = "hierarchy reduce", .stages = {"probe_hierarchy_reduce.comp.glsl"}})) {}

void ProbeHierarchyPass::run(ProbeSet& probes, const std::vector<bool>* only) {
    CT_CHECK_AS(ErrorKind::Usage, std::has_single_bit(unsigned(probes.size)))
        << "--probe-size " << probes.size << ": the hierarchical method needs a power of two";
    CT_CHECK(!only || only->size() == probes.probes.size()) << "one flag per probe";
    const int levels = std::bit_width(unsigned(probes.size));
    const int layers = 6 * int(probes.probes.size()) * probes.layers;
    if (!probes.hierarchy) {
        probes.hierarchy = gl::Texture("probes:hierarchy", {.target = GL_TEXTURE_2D_ARRAY, .format = GL_RG32F, .width = probes.size,
                                                            .height = probes.size, .layers = layers, .levels = levels});
    }
    // Runs of consecutive probes to build: one run of all of them, or one per stale stretch.
    std::vector<std::pair<int, int>> runs;  // first probe, probe count
    for (int p = 0; p < int(probes.probes.size()); ++p) {
        if (only && !(*only)[std::size_t(p)]) continue;
        if (!runs.empty() && runs.back().first + runs.back().second == p)
            ++runs.back().second;
        else
            runs.emplace_back(p, 1);
    }
    glBindTextureUnit(4, probes.surface.id());
    const GLint baseFirst = glGetUniformLocation(base_.id(), "uFirstLayer");
    const GLint reduceFirst = glGetUniformLocation(reduce_.id(), "uFirstLayer");
    glProgramUniform1i(base_.id(), glGetUniformLocation(base_.id(), "uProbeSize"), probes.size);
    glProgramUniform1i(base_.id(), glGetUniformLocation(base_.id(), "uProbeCount"), int(probes.probes.size()));
    glProgramUniform1i(base_.id(), glGetUniformLocation(base_.id(), "uProbeLayers"), probes.layers);
    // One run of slices per layer and stretch of probes (slice 6 (k P + p) + f).
    std::vector<std::pair<int, int>> sliceRuns;
    for (int k = 0; k < probes.layers; ++k)
        for (const auto& [first, count] : runs) sliceRuns.emplace_back(probes.probeSlice(k, first) / 6, count);
    for (const auto& [first, count] : sliceRuns) {
        glUseProgram(base_.id());
        glProgramUniform1i(base_.id(), baseFirst, 6 * first);
        glBindImageTexture(0, probes.hierarchy.id(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RG32F);
        const GLuint groups = GLuint((probes.size + 7) / 8);
        glDispatchCompute(groups, groups, GLuint(6 * count));
        glUseProgram(reduce_.id());
        glProgramUniform1i(reduce_.id(), reduceFirst, 6 * first);
        for (int level = 1; level < levels; ++level) {
            glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
            glBindImageTexture(0, probes.hierarchy.id(), level - 1, GL_TRUE, 0, GL_READ_ONLY, GL_RG32F);
            glBindImageTexture(1, probes.hierarchy.id(), level, GL_TRUE, 0, GL_WRITE_ONLY, GL_RG32F);
            const GLuint g = GLuint(((probes.size >> level) + 7) / 8);
            glDispatchCompute(g, g, GLuint(6 * count));
        }
    }
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
}

std::vector<glm::vec2> ProbeHierarchyPass::read(const ProbeSet& probes, int probe, int face, int level, int layer) {
    const int size = probes.size >> level;
    std::vector<glm::vec2> out(std::size_t(size) * std::size_t(size));
    glGetTextureSubImage(probes.hierarchy.id(), level, 0, 0, probes.probeSlice(layer, probe) + face, size, size, 1, GL_RG, GL_FLOAT,
                         GLsizei(out.size() * sizeof(glm::vec2)), out.data());
    return out;
}

}  // namespace cubetrace
