// The min/max distance hierarchy of the probes, built on the GPU right after the bake, in one
// dispatch: per probe, layer and face the levels l >= 1 (kProbeHierarchyFormat, cells of
// 2^l x 2^l texels) of what the walk in the interval in front of the layer asks, in one fetch:
// the layer's min distance and the previous layer's max, and where all of the layer in the
// cell lies on planes of one normal, the least offset of those planes along it; conservative
// for the finest test's surface reconstruction (shaders/probe_hierarchy.comp.glsl). Level 0 is
// the probe texel itself.
#pragma once

#include <cstdint>
#include <vector>

#include "gl/objects.h"
#include "gl/shader.h"
#include "passes/probes.h"

namespace cubetrace {

/// Texel of cell (0, 0) of level `level` >= 1 in a slice of the hierarchy atlas of probes of
/// size N (the C++ side of hierarchyCell in shaders/common/probe_trace.glsl): level 1 at the
/// origin, N/2 a side; levels 2, 3, ... stacked in a column at x = N/2.
glm::ivec2 hierarchyLevelOrigin(int size, int level);
/// Atlas size per slice: (N/2 + N/4) x N/2 (at least 1 x 1).
glm::ivec2 hierarchyAtlasSize(int size);

/// One cell of the hierarchy, as stored (RGBA32UI, the floats as bits).
struct HierarchyCell {
    glm::vec2 minMax;   ///< layer j's min, layer j - 1's max (negated where interval j is solid)
    float planeOffset;  ///< with a plane key: every layer-j surface point p in the cell has dot(p, -n) >= it
    std::uint32_t planeKey;  ///< the surfaces' packed normal with bit 0 set; kPlaneAny: none, kPlaneNone: no one plane
    static constexpr std::uint32_t kPlaneNone = 0, kPlaneAny = 2;  ///< PROBE_PLANE_NONE, PROBE_PLANE_ANY
};
inline constexpr GLenum kProbeHierarchyFormat = GL_RGBA32UI;

class ProbeHierarchyPass {
public:
    explicit ProbeHierarchyPass(const gl::ShaderSources& shaders);
    /// Allocates probes.hierarchy on first use (probe sizes must be powers of two) and builds it
    /// for every face of every probe, or with `faces`, for the faces set in faces[p] (bit f,
    /// every layer: the ones just baked). Run ProbeSilhouettePass on them first: its flags say
    /// which empty texels count with their neighbours' planes.
    void run(ProbeSet& probes, const std::vector<std::uint32_t>* faces = nullptr);
    /// Level `level` >= 1 of one face of one layer j, per cell (layer j's min, layer j - 1's
    /// max; 0 for layer 0), the max negated where interval j, in front of layer j, is solid;
    /// row 0 = t = 0 (for tests).
    static std::vector<glm::vec2> read(const ProbeSet& probes, int probe, int face, int level, int layer = 0);
    /// The same cells with their plane bounds.
    static std::vector<HierarchyCell> readCells(const ProbeSet& probes, int probe, int face, int level, int layer = 0);

private:
    gl::Program program_;
    gl::Buffer faces_, done_;  ///< the dispatch's face list and per-face counters
};

}  // namespace cubetrace
