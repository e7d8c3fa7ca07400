#include "methods/cubetrace.h"

#include <algorithm>
#include <bit>
#include <string>

#include <cubetrace/error.h>

#include "passes/probe_hierarchy.h"

namespace cubetrace {

namespace {
// Storage buffer bindings of reflection_path.glsl / probe_trace.glsl / cubetrace*.comp.glsl.
constexpr unsigned kSsboProbes = 5;
constexpr unsigned kSsboSelfCells = 7;  // shaders/common/reflection_path.glsl, SelfCells
constexpr unsigned kSsboRayList = 6;

// The mirrors a reflected ray is tested against exactly: all of them. Even a convex mirror
// can meet its own rays again: reflection uses the interpolated shading normal, so near a
// silhouette a reflected ray can dip under the tessellated surface (the reference sees that).
std::vector<std::size_t> selfTestMirrors(const Scene& scene) {
    std::vector<std::size_t> out;
    for (std::size_t i = 0; i < scene.meshes.size(); ++i)
        if (scene.isMirror(scene.meshes[i])) out.push_back(i);
    return out;
}
}  // namespace

CubetraceOptions cubetraceOptions(ProbeWalk walk, const RenderOptions& o) {
    return {.walk = walk,
            .selfExact = o.self == "exact",
            .unresolvedPolicy = o.unresolved == "envmap" ? 0 : o.unresolved == "flag" ? 1 : 2,
            .computePath = o.path == "compute",
            .steps = o.steps,
            .bounces = o.bounces,
            .selfTestBound = o.selfTestBound};
}

CubetraceMethod::CubetraceMethod(const gl::ShaderSources& shaders, const Scene& scene, const CubetraceOptions& options)
    : options_(options), emptyVao_("cubetrace fullscreen"), radianceSampler_("sampler:cubetrace radiance") {
    CT_CHECK_AS(ErrorKind::Usage, options.bounces >= 1) << "--bounces must be at least 1";
    gl::Defines defines = bvhDefines();
    defines.push_back({"UNRESOLVED_POLICY", std::to_string(options.unresolvedPolicy)});
    defines.push_back({"PROBE_TEXEL_BYTES", std::to_string(kProbeTexelBytes)});
    defines.push_back({"MAX_PROBES", std::to_string(kMaxProbes)});
    defines.push_back({"PROBE_HIERARCHY_TEXEL_BYTES", std::to_string(kProbeHierarchyTexelBytes)});
    defines.push_back({options.selfExact ? "SELF_EXACT" : "SELF_PROBE", "1"});
    if (options.walk == ProbeWalk::Hierarchical) defines.push_back({"CUBETRACE_HIER", "1"});
    if (options.walk == ProbeWalk::Linear) {
        defines.push_back({"CUBETRACE_LINEAR", "1"});
        defines.push_back({"LINEAR_STEPS", std::to_string(options.steps)});
    }
    const std::string label(name());
    if (options.computePath) {
        compact_ = gl::buildProgram(shaders, {.label = label + " compact", .stages = {"cubetrace_compact.comp.glsl"}});
        dispatch_ = gl::buildProgram(shaders, {.label = label + " dispatch", .stages = {"cubetrace_dispatch.comp.glsl"}});
        compute_ = gl::buildProgram(shaders, {.label = label, .stages = {"cubetrace.comp.glsl"}, .defines = defines});
    } else {
        fragment_ = gl::buildProgram(shaders, {.label = label, .stages = {"fullscreen.vert.glsl", "cubetrace.frag.glsl"},
                                               .defines = defines});
        mask_ = gl::buildProgram(shaders, {.label = label + " mirror mask", .stages = {"fullscreen.vert.glsl", "mirror_mask.frag.glsl"}});
    }
    if (refinesProbes()) silhouettes_.emplace(shaders);
    glSamplerParameteri(radianceSampler_.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glSamplerParameteri(radianceSampler_.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    prepare(scene);
}

void CubetraceMethod::prepare(const Scene& scene) {
    const std::vector<std::size_t> mirrors = selfTestMirrors(scene);
    bvh_ = GpuBvh(scene, {gatherTriangles(scene), gatherTriangles(scene, mirrors)}, std::string(name()) + " bvh");
    textures_ = SurfaceTextures(scene);
    selfBound_ = options_.selfExact && options_.selfTestBound ? selfTestBound(scene, mirrors) : SelfTestBound{};
    uploadSelfCells();
}

void CubetraceMethod::uploadSelfCells() {
    // Always a buffer at the binding, one unread cell without a grid.
    const float none = kSelfTestNoSkip;
    const bool cells = selfBound_.kind == SelfTestBound::Kind::Cells;
    selfCells_ = gl::Buffer(std::string(name()) + " self-test cells", cells ? selfBound_.cells.size() * sizeof(float) : sizeof(float),
                            cells ? static_cast<const void*>(selfBound_.cells.data()) : &none);
}

void CubetraceMethod::meshesChanged(const Scene& scene, const std::vector<std::size_t>& meshes) {
    // Textures stay. The whole-scene part always holds a moved mesh; the mirrors' part only
    // when a mirror moved (the orbit scene's box leaves the 16k-triangle sphere's BVH alone).
    const std::vector<std::size_t> mirrors = selfTestMirrors(scene);
    const bool mirrorMoved = std::any_of(meshes.begin(), meshes.end(), [&](std::size_t m) {
        return std::find(mirrors.begin(), mirrors.end(), m) != mirrors.end();
    });
    bvh_.rebuild(scene, {gatherTriangles(scene), mirrorMoved ? gatherTriangles(scene, mirrors) : BvhBuildInput{}},
                 {true, mirrorMoved});
    // Convexity and flatness survive affine moves, the margin (angles) may not: again.
    if (mirrorMoved && options_.selfExact && options_.selfTestBound) {
        SelfTestBound moved = selfTestBound(scene, mirrors, &selfBound_);
        const bool sameCells = moved.cells == selfBound_.cells;  // kept: only the mapping changed
        selfBound_ = std::move(moved);
        if (!sameCells) uploadSelfCells();
    }
}

std::string_view CubetraceMethod::name() const {
    switch (options_.walk) {
        case ProbeWalk::Hierarchical: return "cubetrace";
        case ProbeWalk::Dda: return "cubetrace-dda";
        case ProbeWalk::Linear: return "cubetrace-linear";
    }
    return "cubetrace";
}

void CubetraceMethod::bindInputs(const FrameInputs& in) {
    const ProbeSet& probes = *in.probes;
    uploadProbeInfo(probes, probeInfo_);  // every frame: the viewer moves probes within the same set
    in.scene.bind();
    bvh_.bind();
    textures_.bind();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kSsboProbes, probeInfo_.id());
    glBindTextureUnit(1, in.gbuffer.position.id());
    glBindTextureUnit(2, in.gbuffer.normal.id());
    glBindTextureUnit(3, probes.radiance.id());
    glBindSampler(3, radianceSampler_.id());
    glBindImageTexture(4, probes.surface.id(), 0, GL_TRUE, 0, GL_READ_ONLY, GL_RG32UI);
    glBindTextureUnit(5, probes.radianceLayers.id());
    glBindTextureUnit(7, in.gbuffer.ids.id());
    const GLuint program = options_.computePath ? compute_.id() : fragment_.id();
    glProgramUniform1i(program, glGetUniformLocation(program, "uBounces"), options_.bounces);
    glProgramUniform1i(program, glGetUniformLocation(program, "uProbeCount"), GLint(probes.probes.size()));
    glProgramUniform1i(program, glGetUniformLocation(program, "uProbeSize"), probes.size);
    glProgramUniform1i(program, glGetUniformLocation(program, "uProbeLayers"), probes.layers);
    glProgramUniform1i(program, glGetUniformLocation(program, "uMirrorRoot"), bvh_.root(1));
    // The box the probes' surfaces lie in, padded by four texel footprints at the far plane
    // (2 far / N each): a texel's plane, which the walks cross, may stand off its surface by
    // about a footprint. Empty (min > max): no box, walks end only at the last texel.
    const float pad = 8.0f * probes.far / float(probes.size);
    const glm::vec3 contentMin = probes.contents.empty() ? glm::vec3(0.0f) : probes.contents.min - pad;
    const glm::vec3 contentMax = probes.contents.empty() ? glm::vec3(-1.0f) : probes.contents.max + pad;
    glProgramUniform3fv(program, glGetUniformLocation(program, "uProbeContentMin"), 1, &contentMin.x);
    glProgramUniform3fv(program, glGetUniformLocation(program, "uProbeContentMax"), 1, &contentMax.x);
    // Cells bound the elevation for points within the rasterizer's rounding of their triangle;
    // a position rebuilt from a host's depth may lie much farther off (its depth steps): the
    // self-test is then never skipped by cells. The convex and flat bounds need only the point
    // on the outside, where the host pass pushes it (shaders/host_gbuffer.comp.glsl).
    const bool bound = selfBound_.kind != SelfTestBound::Kind::None &&
                       !(selfBound_.kind == SelfTestBound::Kind::Cells && in.gbuffer.positionsFromDepth);
    glProgramUniform1i(program, glGetUniformLocation(program, "uSelfBoundMesh"), bound ? GLint(selfBound_.mesh) : -1);
    const int kind = !bound ? 0 : selfBound_.kind == SelfTestBound::Kind::Flat ? 2 : selfBound_.kind == SelfTestBound::Kind::Cells ? 3 : 1;
    glProgramUniform1i(program, glGetUniformLocation(program, "uSelfBoundKind"), kind);
    glProgramUniform1f(program, glGetUniformLocation(program, "uSelfBoundMargin"), selfBound_.margin);
    glProgramUniform3fv(program, glGetUniformLocation(program, "uSelfCellsMin"), 1, &selfBound_.cellsMin.x);
    glProgramUniform1f(program, glGetUniformLocation(program, "uSelfCellSize"), selfBound_.cellSize);
    glProgramUniform3iv(program, glGetUniformLocation(program, "uSelfCellCount"), 1, &selfBound_.cellCount.x);
    glProgramUniformMatrix4fv(program, glGetUniformLocation(program, "uSelfCellsFromWorld"), 1, GL_FALSE, &selfBound_.cellsFromWorld[0][0]);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kSsboSelfCells, selfCells_.id());
    if (options_.walk == ProbeWalk::Hierarchical) {
        CT_CHECK(bool(probes.hierarchy)) << "the probe hierarchy was not built";
        // Bytes per ray count kProbeHierarchyTexelBytes per hierarchy fetch; its format is the
        // hierarchy pass's choice, so checked here where the walk meets it.
        CT_CHECK(gl::texelBytes(probes.hierarchy.desc().format) == kProbeHierarchyTexelBytes)
            << "probe hierarchy texels are " << gl::texelBytes(probes.hierarchy.desc().format) << " bytes, but fetches are counted as "
            << kProbeHierarchyTexelBytes;
        glBindImageTexture(5, probes.hierarchy.id(), 0, GL_TRUE, 0, GL_READ_ONLY, kProbeHierarchyFormat);
        glProgramUniform1i(program, glGetUniformLocation(program, "uHierarchyLevels"), std::bit_width(unsigned(probes.size)));
    }
}

void CubetraceMethod::probesBaked(const GpuScene& scene, ProbeSet& probes, const std::vector<std::uint32_t>* faces) {
    // The probes hold what bvh_'s part 0 holds but for the meshes they leave out: with --self
    // exact every mirror (skipped); otherwise mirrors that contain a probe's centre, which
    // count only where they lie on a neighbour's plane.
    if (!silhouettes_) return;
    uploadProbeInfo(probes, probeInfo_);
    silhouettes_->run(scene, bvh_, probeInfo_, options_.selfExact, probes, faces);
}

void CubetraceMethod::trace(const FrameInputs& in, ReflectionTarget& target) {
    CT_CHECK(in.probes != nullptr) << name() << " needs probes";
    bindInputs(in);
    if (!options_.computePath) {
        glBindFramebuffer(GL_FRAMEBUFFER, target.framebuffer.id());
        glViewport(0, 0, target.width, target.height);
        glBindVertexArray(emptyVao_.id());
        // The mirror mask into the stencil, then the tracing shader on the masked pixels only.
        // A full-screen pass that discards off the mirrors still runs, in a software rasterizer,
        // the shader's straight-line code for every pixel (about 10 ms at 256 x 256 on llvmpipe);
        // the stencil test rejects those pixels before any shader runs.
        // The stencil write mask is gl::StateGuard's (every bit), for the clear and REPLACE.
        glEnable(GL_STENCIL_TEST);
        const GLint zero = 0;
        glClearNamedFramebufferiv(target.framebuffer.id(), GL_STENCIL, 0, &zero);
        glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
        glStencilFunc(GL_ALWAYS, 1, 0xFF);
        glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
        glUseProgram(mask_.id());
        glDrawArrays(GL_TRIANGLES, 0, 3);
        glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
        glStencilFunc(GL_EQUAL, 1, 0xFF);
        glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
        glUseProgram(fragment_.id());
        glDrawArrays(GL_TRIANGLES, 0, 3);
        glStencilFunc(GL_ALWAYS, 0, ~0u);  // back to what gl::StateGuard sets
        glDisable(GL_STENCIL_TEST);
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
    } else {
        const std::size_t bytes = (4 + std::size_t(target.width) * std::size_t(target.height)) * sizeof(std::uint32_t);
        if (rayList_.size() != bytes) rayList_ = gl::Buffer("cubetrace ray list", bytes, nullptr, GL_DYNAMIC_STORAGE_BIT);
        const std::uint32_t zero[4] = {0, 0, 0, 0};
        rayList_.upload(zero, sizeof zero);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kSsboRayList, rayList_.id());
        glUseProgram(compact_.id());
        glDispatchCompute(GLuint((target.width + 7) / 8), GLuint((target.height + 7) / 8), 1);
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
        glUseProgram(dispatch_.id());
        glDispatchCompute(1, 1, 1);
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_COMMAND_BARRIER_BIT);
        glBindImageTexture(0, target.color.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA16F);
        glBindImageTexture(1, target.hit.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
        glBindImageTexture(2, target.info.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32UI);
        glUseProgram(compute_.id());
        glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, rayList_.id());
        glDispatchComputeIndirect(sizeof(std::uint32_t));  // dispatch[3] follows rayCount
        glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, 0);
        glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT |
                        GL_FRAMEBUFFER_BARRIER_BIT);
    }
    glBindSampler(3, 0);
}

}  // namespace cubetrace
