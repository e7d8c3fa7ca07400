// The min/max distance hierarchy of the probes, built on the GPU right after the bake: per
// probe, layer and face a mip chain of (min, max) distance (RG32F), conservative for the finest
// test's surface reconstruction (shaders/probe_hierarchy_base.comp.glsl).
#pragma once

#include <vector>

#include "gl/objects.h"
#include "gl/shader.h"
#include "passes/probes.h"

namespace cubetrace {

class ProbeHierarchyPass {
public:
    explicit ProbeHierarchyPass(const gl::ShaderSources& shaders);
    /// Allocates probes.hierarchy on first use (probe sizes must be powers of two) and builds it
    /// for every probe, or with `only`, for the probes i with only[i] (the ones just baked).
    void run(ProbeSet& probes, const std::vector<bool>* only = nullptr);
    /// Level `level` of one face of one layer, (min, max) per cell (max negated where the
    /// interval in front of the layer is solid), row 0 = t = 0 (for tests).
    static std::vector<glm::vec2> read(const ProbeSet& probes, int probe, int face, int level, int layer = 0);

private:
    gl::Program base_, reduce_;
};

}  // namespace cubetrace
