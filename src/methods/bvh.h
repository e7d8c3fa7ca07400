// A bounding volume hierarchy over world-space triangles, built by Embree's own BVH builder
// (rtcBuildBVH, binned SAH) and flattened depth-first into the arrays that the `exact` method
// uploads as std430 storage buffers (shaders/common/bvh.glsl traverses them).
//
// Flat layout (32 bytes per node, the std430 layout of BvhNode in bvh.glsl):
//   boundsMin, first, boundsMax, count
//   count > 0  leaf: triangles [first, first + count) of the leaf-ordered triangle array
//   count == 0 inner node: children at (this index + 1) and `first` (depth-first order puts the
//              first child right after its parent, so only the second one needs an index)
// Node 0 is the root. An empty input gives no nodes at all (the shader checks the node count),
// one triangle gives a single leaf as the root.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include <cubetrace/scene.h>

#include "gl/objects.h"
#include "gl/shader.h"

namespace cubetrace {

namespace binding {
// Storage buffer bindings of shaders/common/bvh.glsl (0 is the materials buffer).
inline constexpr unsigned kSsboBvhNodes = 1;
inline constexpr unsigned kSsboBvhTriangles = 2;
inline constexpr unsigned kSsboBvhAttributes = 3;
}  // namespace binding

/// One world-space triangle and where it came from.
struct BvhInputTriangle {
    glm::vec3 v0, v1, v2;  ///< world positions, as worldVertices() computes them
    std::uint32_t mesh;    ///< index into Scene::meshes
    std::uint32_t prim;    ///< triangle index within the mesh (indices[3 * prim ...])
};

/// The triangles a BVH is built over.
struct BvhBuildInput {
    std::vector<BvhInputTriangle> triangles;
};

/// Every triangle of every mesh, in mesh order.
BvhBuildInput gatherTriangles(const Scene& scene);
/// The triangles of the chosen meshes only (e.g. one mirror's own BVH, for self-reflections).
/// Throws Error(Internal) for a mesh index out of range.
BvhBuildInput gatherTriangles(const Scene& scene, std::span<const std::size_t> meshes);

/// std430 layout of BvhNode in shaders/common/bvh.glsl (see the layout note at the top).
struct BvhNode {
    glm::vec3 boundsMin;
    std::int32_t first;
    glm::vec3 boundsMax;
    std::int32_t count;
};
static_assert(sizeof(BvhNode) == 32, "BvhNode must match the std430 layout of bvh.glsl");

/// The deepest leaf a build may produce (root = depth 0). The GLSL traversal stack has this
/// many entries: an ordered walk pushes at most one node per level it descends.
inline constexpr int kBvhMaxDepth = 64;

struct BvhBuildOptions {
    int maxLeafSize = 4;           ///< triangles per leaf at most
    float traversalCost = 1.0f;    ///< SAH cost of one node visit, relative to...
    float intersectionCost = 1.0f; ///< ...one ray-triangle test
};

struct FlatBvh {
    std::vector<BvhNode> nodes;
    /// Leaf order: triangle i of the GPU arrays is input.triangles[triangleOrder[i]].
    std::vector<std::uint32_t> triangleOrder;
    int depth = 0;  ///< deepest leaf (root = 0); 0 also for an empty BVH
    int leafCount = 0;
};

/// Builds with rtcNewBVH + rtcBuildBVH (RTC_BUILD_QUALITY_HIGH, branching factor 2, no spatial
/// splits, so every triangle lies in exactly one leaf) and flattens depth-first. Throws
/// Error(Internal) with Embree's error code when Embree fails.
FlatBvh buildBvh(const BvhBuildInput& input, const BvhBuildOptions& options = {});

/// std430 layout of BvhTriangle in bvh.glsl: what the intersection test reads.
struct GpuBvhTriangle {
    glm::vec3 v0;
    std::uint32_t mesh;
    glm::vec3 v1;
    std::uint32_t prim;
    glm::vec3 v2;
    std::uint32_t material;
};
static_assert(sizeof(GpuBvhTriangle) == 48, "GpuBvhTriangle must match the std430 layout of bvh.glsl");

/// std430 layout of BvhAttributes in bvh.glsl: what shading a hit reads. Kept apart from the
/// triangles so that traversal streams 48 bytes per triangle test, not 112.
struct GpuBvhAttributes {
    glm::vec4 normalU[3];  ///< world unit normal of each vertex, w = texture u
    glm::vec4 v;           ///< texture v of the three vertices, w unused
};
static_assert(sizeof(GpuBvhAttributes) == 64, "GpuBvhAttributes must match the std430 layout of bvh.glsl");

/// The defines every program that includes shaders/common/bvh.glsl needs: the traversal
/// stack (kBvhMaxDepth) and the std430 record sizes the traversal counts bytes read with.
gl::Defines bvhDefines();

/// The leaf-ordered triangle arrays of a BVH built over `input` (taken from `scene`).
struct BvhGpuArrays {
    std::vector<GpuBvhTriangle> triangles;
    std::vector<GpuBvhAttributes> attributes;
};
BvhGpuArrays makeBvhGpuArrays(const Scene& scene, const BvhBuildInput& input, const FlatBvh& bvh);

/// A BVH in storage buffers at the bindings of bvh.glsl.
class GpuBvh {
public:
    GpuBvh() = default;
    /// Builds over `input` (gathered from `scene`) and uploads; `label` names the buffers.
    GpuBvh(const Scene& scene, const BvhBuildInput& input, std::string_view label, const BvhBuildOptions& options = {});
    /// Several BVHs in one set of buffers (bound together), each with its own root: e.g. the
    /// whole scene and the mirrors alone. root(k) is part k's root node, -1 for an empty part.
    GpuBvh(const Scene& scene, const std::vector<BvhBuildInput>& parts, std::string_view label,
           const BvhBuildOptions& options = {});
    /// Rebuilds the parts p with rebuild[p] from parts[p] (the others keep their build; their
    /// entries in `parts` are not read) and uploads the set again: a moved mesh costs only
    /// the parts that hold it. A BVH of several parts keeps a CPU copy of each (flattened nodes
    /// and about 112 bytes per triangle) for this; a single-part one keeps none and must be
    /// rebuilt whole. Exception-safe: a build that throws leaves the BVH as it was.
    void rebuild(const Scene& scene, const std::vector<BvhBuildInput>& parts, const std::vector<bool>& rebuild);
    void bind() const;
    int root(std::size_t part = 0) const { return roots_.at(part); }
    std::size_t nodeCount() const { return nodeCount_; }
    std::size_t triangleCount() const { return triangleCount_; }
    int depth() const { return depth_; }
    double buildMs() const { return buildMs_; }  ///< Embree build + flattening, CPU wall time

private:
    /// One part as built, before concatenation (its own node and triangle indices).
    struct Part {
        FlatBvh bvh;
        BvhGpuArrays arrays;
    };
    Part buildPart(const Scene& scene, const BvhBuildInput& input);
    void upload(const std::vector<Part>& parts);

    std::string label_;
    BvhBuildOptions options_;
    std::size_t partCount_ = 0;
    std::vector<Part> parts_;  ///< kept when there are several, for rebuild()
    gl::Buffer nodes_, triangles_, attributes_;
    std::vector<std::int32_t> roots_;
    std::size_t nodeCount_ = 0, triangleCount_ = 0;
    int depth_ = 0;
    double buildMs_ = 0.0;
};

}  // namespace cubetrace
