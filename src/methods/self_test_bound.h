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
//
// Any other mirrors (several meshes, a concave one) get a grid of cells over their bounds
// (Kind::Cells). Per mirror triangle T, e_T bounds the sine of the elevation above T's plane
// (front side) at which anything of the mirrors is seen from a point of T: a ray leaving T with
// dot(dir, face normal) > e_T meets no mirror. A point of U at height h above T's plane and d
// from T along it is seen at sine h / sqrt(h^2 + d^2) at most. Per triangle U, with H the most
// its corners rise above T's plane: nothing (0) where H <= 0; for U apart from T, the least of
// H over the boxes' distance and, per quarter of U, its highest corner against its distance
// from T in T's plane; for a neighbour across a corner v, U's directions from v (in eight
// pieces, heights and distances grow in proportion along each) against the cone of T's corner
// at v, which holds T; the fold's sine for a neighbour that shares an edge (U rises from the
// edge at that angle, T lies on the other side); 1 (anything) where U reaches over T. A BVH
// over the mirrors' triangles prunes what lies below T's plane or too low for its distance;
// e_T then grows by 4 % of itself for a G-buffer point rounded off T (cellsBound). A
// cell holds the largest e_T + margin_T of the triangles that pass through it (grown by the
// G-buffer's rounding): a ray from a G-buffer mirror point in the cell, its normal not turned,
// meets no mirror where dot(dir, n) exceeds it. Convex and gently curved parts of a mesh (a
// torus's outer half and much of its hole, separate convex parts) skip; deep hollows and parts
// below others do not.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <cubetrace/scene.h>

namespace cubetrace {

struct SelfTestBound {
    enum class Kind { None, Convex, Flat, Cells };
    Kind kind = Kind::None;
    std::size_t mesh = 0;  ///< the scene's one mirror mesh (kind != None)
    float margin = 2.0f;   ///< skip where dot(dir, n) > margin (n the G-buffer normal)
    /// The object-space geometry the kind was found for, None included: convexity and
    /// flatness survive a rotation, a shift and a uniform scale by at most 1, so a mesh moved
    /// so reuses the kind and only gets a new margin (a viewer dragging a concave mirror does
    /// not redo the exhaustive test). Any other move tests anew: the test passes within a
    /// tolerance, and a stretch or an enlargement magnifies the relief below it.
    std::vector<glm::vec3> positions, normals;
    std::vector<std::uint32_t> indices;
    /// Kind::Cells: cell (x, y, z) spans cellsMin + cellSize * [x, x + 1) x ... and holds, at
    /// cells[(z * cellCount.y + y) * cellCount.x + x], the least dot(dir, n) past which a ray
    /// leaving a mirror point in it meets no mirror; kNoSkip where some triangle there allows none.
    glm::vec3 cellsMin{0.0f};
    float cellSize = 0.0f;
    glm::ivec3 cellCount{0};
    std::vector<float> cells;
    /// Where a world point lies in the world the cells were made in: identity, but for one mirror
    /// mesh moved since by a rotation, a shift and a uniform scale by at most 1 (which keep every
    /// angle the cells hold, and lift nothing they took for flat), whose cells are kept, not made
    /// anew; `cellsWorldFromObject` is its placement when they were made.
    glm::mat4 cellsFromWorld{1.0f};
    glm::mat4 cellsWorldFromObject{1.0f};
    /// How far off its triangle a G-buffer point may land (rounding), in the cells' world, with
    /// room for the mesh to move out to four times its magnitude and extent; every cell a
    /// triangle passes through is grown by it. `cellsExtent`: the mirrors' extent, of which the
    /// pad's part that does not grow with the coordinates' magnitude is 4e-5, and what the cells
    /// counted as on a triangle's plane 1e-5 at most. Cells are kept after a move only while the
    /// pad covers the new place's rounding and every triangle's "on the plane" stays within 0.4
    /// of its least ray offset there.
    float cellsPad = 0.0f;
    float cellsExtent = 0.0f;
};

/// Where cell (x, y, z) of a Kind::Cells bound lies in SelfTestBound::cells.
std::size_t selfTestCellIndex(const SelfTestBound& bound, glm::ivec3 cell);
/// The threshold of the cell a world point lies in (through cellsFromWorld, clamped to the
/// grid), as shaders/common/reflection_path.glsl looks it up.
float selfTestCellAt(const SelfTestBound& bound, glm::vec3 worldPoint);

/// A cell threshold no unit dot product exceeds.
inline constexpr float kSelfTestNoSkip = 2.0f;
/// Cells along the mirrors' longest extent (Kind::Cells).
inline constexpr int kSelfTestCellsPerSide = 64;

/// The bound for a scene whose mirrors are `mirrors` (mesh indices): Convex or Flat where there
/// is exactly one and it is, else Cells (None without mirrors, or where no cell allows a skip).
/// The convexity test is exhaustive (every vertex against every face plane, early out on the
/// first one in front), so a mesh past kSelfTestBoundMaxWork vertex-plane pairs goes straight
/// to the cells; `previous` (the last bound) saves it when only the mesh's transform changed.
/// The cells are made anew (a mirror moved relative to another changes them), except for one
/// mirror mesh moved rigidly or scaled uniformly (SelfTestBound::cellsFromWorld); more than
/// kSelfTestCellsMaxTriangles mirror triangles get None.
SelfTestBound selfTestBound(const Scene& scene, const std::vector<std::size_t>& mirrors, const SelfTestBound* previous = nullptr);
inline constexpr double kSelfTestBoundMaxWork = 4.0e8;
inline constexpr std::size_t kSelfTestCellsMaxTriangles = 2'000'000;

}  // namespace cubetrace
