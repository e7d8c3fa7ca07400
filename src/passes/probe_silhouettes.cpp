#include "passes/probe_silhouettes.h"

#include <string>

#include <cubetrace/error.h>

namespace cubetrace {

namespace {
// Storage buffer bindings of probe_silhouettes.comp.glsl (BVH at 1-3, materials at 0).
constexpr unsigned kSsboProbes = 5;
constexpr unsigned kSsboSlices = 6;
constexpr unsigned kSsboFlagged = 7;
// Texels the list holds (8 bytes each, after a 16-byte header): step 2 takes 4 a workgroup in
// one dispatch row, so at most 4 x 65535. Texels past it are sampled in step 0, slower.
constexpr std::uint32_t kFlaggedCapacity = 4u * 65535u;

gl::Program stepProgram(const gl::ShaderSources& shaders, int step) {
    gl::Defines defines = bvhDefines();
    defines.push_back({"SILHOUETTE_STEP", std::to_string(step)});
    return gl::buildProgram(shaders, {.label = "probe silhouettes " + std::to_string(step), .stages = {"probe_silhouettes.comp.glsl"},
                                      .defines = defines});
}
}  // namespace

ProbeSilhouettePass::ProbeSilhouettePass(const gl::ShaderSources& shaders)
    : flag_(stepProgram(shaders, 0)),
      size_(stepProgram(shaders, 1)),
      sample_(stepProgram(shaders, 2)),
      flagged_("probe silhouette texels", 16 + std::size_t(kFlaggedCapacity) * 8, nullptr, GL_DYNAMIC_STORAGE_BIT) {}

void ProbeSilhouettePass::run(const GpuScene& scene, const GpuBvh& bvh, const gl::Buffer& probeInfo, bool skipMirrors,
                              ProbeSet& probes, const std::vector<std::uint32_t>* faces) {
    const int count = int(probes.probes.size());
    const std::vector<std::uint32_t> slices = probes.slices(1, faces);  // layer 0 of each stale face
    if (slices.empty()) return;
    const std::size_t sliceBytes = std::size_t(6 * count) * sizeof(std::uint32_t);
    if (slices_.size() < sliceBytes) slices_ = gl::Buffer("probe silhouette slices", sliceBytes);
    slices_.upload(slices.data(), slices.size() * sizeof(std::uint32_t));
    const std::uint32_t zero[4] = {0, 0, 0, 0};
    flagged_.upload(zero, sizeof zero);

    for (const gl::Program* program : {&flag_, &size_, &sample_}) {
        const GLuint prog = program->id();
        glProgramUniform1i(prog, glGetUniformLocation(prog, "uProbeSize"), probes.size);
        glProgramUniform1i(prog, glGetUniformLocation(prog, "uProbeCount"), count);
        glProgramUniform1i(prog, glGetUniformLocation(prog, "uProbeLayers"), probes.layers);
        glProgramUniform1i(prog, glGetUniformLocation(prog, "uSkipMirrors"), skipMirrors ? 1 : 0);
        glProgramUniform1ui(prog, glGetUniformLocation(prog, "uFlaggedCapacity"), kFlaggedCapacity);
    }
    scene.bind();
    bvh.bind();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kSsboProbes, probeInfo.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kSsboSlices, slices_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kSsboFlagged, flagged_.id());
    glBindImageTexture(4, probes.surface.id(), 0, GL_TRUE, 0, GL_READ_ONLY, GL_RG32UI);
    glBindImageTexture(1, probes.surface.id(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RG32UI);
    glUseProgram(flag_.id());
    const GLuint groups = GLuint((probes.size + 31) / 32);  // 8 x 8 invocations of 4 x 4 texels
    glDispatchCompute(groups, groups, GLuint(slices.size()));
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    glUseProgram(size_.id());
    glDispatchCompute(1, 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_COMMAND_BARRIER_BIT);
    glUseProgram(sample_.id());
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, flagged_.id());
    glDispatchComputeIndirect(sizeof(std::uint32_t));  // dispatch[3] follows flaggedCount
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, 0);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
}

}  // namespace cubetrace
