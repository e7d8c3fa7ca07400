#include "passes/probe_hierarchy.h"

#include <bit>

#include <cubetrace/error.h>

namespace cubetrace {

glm::ivec2 hierarchyLevelOrigin(int size, int level) {
    const int half = size >> 1;
    return level == 1 ? glm::ivec2(0) : glm::ivec2(half, half - (size >> (level - 1)));
}

glm::ivec2 hierarchyAtlasSize(int size) { return glm::max(glm::ivec2((size >> 1) + (size >> 2), size >> 1), glm::ivec2(1)); }

ProbeHierarchyPass::ProbeHierarchyPass(const gl::ShaderSources& shaders)
    : program_(gl::buildProgram(shaders, {.label = "probe hierarchy", .stages = {"probe_hierarchy.comp.glsl"}})) {}

void ProbeHierarchyPass::run(ProbeSet& probes, const std::vector<std::uint32_t>* faces) {
    CT_CHECK_AS(ErrorKind::Usage, std::has_single_bit(unsigned(probes.size)))
        << "--probe-size " << probes.size << ": the hierarchical method needs a power of two";
    const int count = int(probes.probes.size());
    if (!probes.hierarchy) {
        const glm::ivec2 atlas = hierarchyAtlasSize(probes.size);
        probes.hierarchy = gl::Texture("probes:hierarchy", {.target = GL_TEXTURE_2D_ARRAY, .format = kProbeHierarchyFormat, .width = atlas.x,
                                                            .height = atlas.y, .layers = 6 * count * probes.layers});
    }
    // Each stale face, 6 p + f (its layer-0 slice): a workgroup builds every layer of it.
    const std::vector<std::uint32_t> stale = probes.slices(1, faces);
    if (stale.empty()) return;
    const std::size_t bytes = stale.size() * sizeof(std::uint32_t);
    if (faces_.size() < bytes) {
        // Room for every face of the set: later partial rebuilds reuse the buffers.
        const std::size_t all = std::size_t(6 * count) * sizeof(std::uint32_t);
        faces_ = gl::Buffer("probe hierarchy faces", all);
        done_ = gl::Buffer("probe hierarchy counters", all);
    }
    faces_.upload(stale.data(), bytes);
    glClearNamedBufferSubData(done_.id(), GL_R32UI, 0, GLsizeiptr(bytes), GL_RED_INTEGER, GL_UNSIGNED_INT, nullptr);
    const GLuint prog = program_.id();
    glUseProgram(prog);
    glProgramUniform1i(prog, glGetUniformLocation(prog, "uProbeSize"), probes.size);
    glProgramUniform1i(prog, glGetUniformLocation(prog, "uProbeCount"), count);
    glProgramUniform1i(prog, glGetUniformLocation(prog, "uProbeLayers"), probes.layers);
    glProgramUniform1i(prog, glGetUniformLocation(prog, "uLevels"), std::bit_width(unsigned(probes.size)));
    glBindImageTexture(4, probes.surface.id(), 0, GL_TRUE, 0, GL_READ_ONLY, GL_RG32UI);
    glBindImageTexture(0, probes.hierarchy.id(), 0, GL_TRUE, 0, GL_READ_WRITE, kProbeHierarchyFormat);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, faces_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 7, done_.id());
    // A workgroup covers 64 x 64 texels of one face, every layer (8 x 8 invocations of 8 x 8).
    const GLuint groups = GLuint(std::max(1, probes.size / 64));
    glDispatchCompute(groups, groups, GLuint(stale.size()));
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
}

std::vector<HierarchyCell> ProbeHierarchyPass::readCells(const ProbeSet& probes, int probe, int face, int level, int layer) {
    CT_CHECK(level >= 1 && (probes.size >> level) >= 1) << "hierarchy level " << level << " of a " << probes.size << "² probe";
    const int size = probes.size >> level;
    const glm::ivec2 origin = hierarchyLevelOrigin(probes.size, level);
    std::vector<glm::uvec4> bits(std::size_t(size) * std::size_t(size));
    glGetTextureSubImage(probes.hierarchy.id(), 0, origin.x, origin.y, probes.probeSlice(layer, probe) + face, size, size, 1,
                         GL_RGBA_INTEGER, GL_UNSIGNED_INT, GLsizei(bits.size() * sizeof(glm::uvec4)), bits.data());
    std::vector<HierarchyCell> out(bits.size());
    for (std::size_t i = 0; i < bits.size(); ++i)
        out[i] = {.minMax = {std::bit_cast<float>(bits[i].x), std::bit_cast<float>(bits[i].y)},
                  .planeOffset = std::bit_cast<float>(bits[i].z),
                  .planeKey = bits[i].w};
    return out;
}

std::vector<glm::vec2> ProbeHierarchyPass::read(const ProbeSet& probes, int probe, int face, int level, int layer) {
    const std::vector<HierarchyCell> cells = readCells(probes, probe, face, level, layer);
    std::vector<glm::vec2> out(cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i) out[i] = cells[i].minMax;
    return out;
}

}  // namespace cubetrace
