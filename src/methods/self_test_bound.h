// When the exact self-test of a reflected ray can be skipped (cubetrace --self exact): the
// reflector is traced through the mirrors' BVH on every segment, and a ray leaving a mirror's
// surface starts inside that BVH's boxes, so even a certain miss walks down to the leaves
// around its origin — most of the bytes a cubetrace ray reads. Where the scene has one mirror
// mesh and it is convex or flat, no ray leaving its surface the right way can meet it again:
//  - convex: every vertex lies on or behind every face's plane (faces oriented like their
//    vertex normals), so the whole mesh lies behind the plane of the face a ray leaves from,
//    and a ray going into that plane's front half-space never comes back to it;
//  - flat: every vertex lies on one plane, which a ray that leaves it never meets again.
// The G-buffer's normal is the interpolated vertex normal (flipped toward the eye, flagged
// when it was), not the face's: `margin` is the largest chord between a vertex normal and
// the face normals around it, so dot(dir, n) > margin puts the ray in the face's front
// half-space (|dir| = 1), whatever point of the face it leaves from.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <cubetrace/scene.h>

namespace cubetrace {

struct SelfTestBound {
    enum class Kind { None, Convex, Flat };
    Kind kind = Kind::None;
    std::size_t mesh = 0;  ///< the scene's one mirror mesh (kind != None)
    float margin = 2.0f;   ///< skip where dot(dir, n) > margin (n the G-buffer normal)
    /// The object-space geometry the kind was found for, None included: convexity and
    /// flatness survive any affine move, so a moved mesh reuses the kind and only gets a new
    /// margin (a viewer dragging a concave mirror does not redo the exhaustive test).
    std::vector<glm::vec3> positions, normals;
    std::vector<std::uint32_t> indices;
};

/// The bound for a scene whose mirrors are `mirrors` (mesh indices): None unless there is
/// exactly one, convex or flat. The test is exhaustive (every vertex against every face
/// plane, early out on the first one in front), so meshes past kSelfTestBoundMaxWork
/// vertex-plane pairs get None rather than a long load; `previous` (the last bound) saves it
/// when only the mesh's transform changed.
SelfTestBound selfTestBound(const Scene& scene, const std::vector<std::size_t>& mirrors, const SelfTestBound* previous = nullptr);
inline constexpr double kSelfTestBoundMaxWork = 4.0e8;

}  // namespace cubetrace
