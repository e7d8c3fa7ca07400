// The silhouettes of the probes' layer 0 on their empty side, to a quarter texel: right after
// the bake, each empty texel beside a surface is flagged and sampled 4 x 4 with exact rays
// through the scene's BVH (shaders/probe_silhouettes.comp.glsl), the flagged texels
// compacted into a list first so that the rays run in full workgroups. The walk's silhouette
// rules read the result; the min/max hierarchy reads the flags.
#pragma once

#include <cstdint>
#include <vector>

#include "gl/objects.h"
#include "gl/shader.h"
#include "methods/bvh.h"
#include "passes/gpu_scene.h"
#include "passes/probes.h"

namespace cubetrace {

class ProbeSilhouettePass {
public:
    explicit ProbeSilhouettePass(const gl::ShaderSources& shaders);
    /// Refines layer 0 of every face of every probe, or with `faces`, of the faces set in
    /// faces[p] (bit f: the ones just baked). `bvh` holds the scene as part 0 (the probes'
    /// geometry, mirrors included); with `skipMirrors` its mirror triangles are passed over
    /// (the probes left every mirror out). `probeInfo` holds the probes as the walk reads them
    /// (ProbeInfo of shaders/common/probe_trace.glsl). Binds the scene's materials.
    void run(const GpuScene& scene, const GpuBvh& bvh, const gl::Buffer& probeInfo, bool skipMirrors, ProbeSet& probes,
             const std::vector<std::uint32_t>* faces = nullptr);

private:
    gl::Program flag_, size_, sample_;  ///< the shader's three steps
    gl::Buffer slices_;                 ///< step 0's slice list
    gl::Buffer flagged_;                ///< the flagged texels, their count and step 2's dispatch size
};

}  // namespace cubetrace
