// The cubemap tracing methods: every mirror pixel's reflected ray traced through the probes'
// depth profiles (shaders/common/probe_trace.glsl), the reflector itself tested exactly
// (--self exact) and rays no probe can decide handled by a policy (--unresolved).
//   cubetrace         the texel walk over the min/max hierarchy (default): same answers, few fetches
//   cubetrace-dda     exact texel walk: every texel the ray passes, once
//   cubetrace-linear  the thesis' fixed steps + secant refinement (baseline)
// Both share one GLSL core, selected by #define, and run as a fragment pass over the mirror
// mask or as a compute dispatch over a compacted ray list (--path).
#pragma once

#include <optional>

#include "methods/bvh.h"
#include "methods/exact.h"
#include "methods/method.h"
#include "methods/self_test_bound.h"
#include "passes/probe_silhouettes.h"

namespace cubetrace {

enum class ProbeWalk { Hierarchical, Dda, Linear };

struct CubetraceOptions {
    ProbeWalk walk = ProbeWalk::Dda;
    bool selfExact = true;        ///< --self exact (default) or probe
    int unresolvedPolicy = 2;     ///< 0 envmap, 1 flag, 2 exact (shaders/common/reflection_path.glsl)
    bool computePath = false;     ///< --path compute
    int steps = 256;              ///< cubetrace-linear
    int bounces = 3;
    bool selfTestBound = true;    ///< skip the self-test where it provably misses (self_test_bound.h)
};

/// Parses the RenderOptions strings (validated by validateRenderOptions) into options.
CubetraceOptions cubetraceOptions(ProbeWalk walk, const RenderOptions& options);

class CubetraceMethod final : public ReflectionMethod {
public:
    CubetraceMethod(const gl::ShaderSources& shaders, const Scene& scene, const CubetraceOptions& options);
    std::string_view name() const override;
    bool usesProbes() const override { return true; }
    bool tracesProbeLayers() const override { return true; }
    bool probesExcludeMirrors() const override { return options_.selfExact; }
    bool countsFetches() const override { return true; }
    bool countsBytes() const override { return true; }
    bool usesHierarchy() const override { return options_.walk == ProbeWalk::Hierarchical; }
    void trace(const FrameInputs& inputs, ReflectionTarget& target) override;
    /// The silhouette pass (passes/probe_silhouettes.h) for the walks that read it: cubetrace
    /// and cubetrace-dda (cubetrace-linear, the thesis' baseline, keeps the texel-wide rule).
    void probesBaked(const GpuScene& scene, ProbeSet& probes, const std::vector<std::uint32_t>* faces) override;
    bool refinesProbes() const override { return options_.walk != ProbeWalk::Linear; }
    void prepare(const Scene& scene) override;
    void meshesChanged(const Scene& scene, const std::vector<std::size_t>& meshes) override;

private:
    void bindInputs(const FrameInputs& inputs);
    void uploadSelfCells();  // selfBound_'s cells into selfCells_

    CubetraceOptions options_;
    gl::Program fragment_, mask_, compact_, dispatch_, compute_;
    gl::VertexArray emptyVao_;
    gl::Sampler radianceSampler_;
    std::optional<ProbeSilhouettePass> silhouettes_;  ///< for the walks that refinesProbes()
    GpuBvh bvh_;  ///< part 0: the whole scene (exact fallback), part 1: the mirrors (self exact)
    SelfTestBound selfBound_;
    SurfaceTextures textures_;
    gl::Buffer probeInfo_, rayList_;
    gl::Buffer selfCells_;  ///< SelfTestBound::cells at kSsboSelfCells (one unread cell without)
};

}  // namespace cubetrace
