// Automatic probe placement: where to put a scene's probes so that, with their depth layers,
// they answer the mirrors' reflected rays themselves.
#pragma once

#include <vector>

#include <cubetrace/scene.h>

namespace cubetrace {

struct ProbePlacementOptions {
    int budget = 4;              ///< --probe-budget: probes for the whole scene
    int layers = 4;              ///< --layers: depth layers each probe stores per texel
    bool viewDependent = false;  ///< --placement view: score with the scene camera's reflected rays
    int probeSize = 512;         ///< --probe-size: texel footprints set the clearance and the silhouette margin
};

/// Automatic probe centres for the whole scene (docs/tracing.md, "Probe placement"); the
/// scene's own probes (Scene::probes) are not consulted: the renderer decides which to use.
/// The constants and their reasons are in probe_placement.cpp.
///
/// Segments. A segment is a reflected ray from a mirror point to where a probe must follow it:
/// the first non-mirror surface it meets (its end nudged 0.1 % back toward the mirror), the
/// first mirror it meets (mirrors are traced exactly, so a probe need not see past one), or,
/// for a ray into the sky, the exit of the scene's bounds (a sky ray is answered when the probe
/// sees free space out to there). By default the segments do not depend on the camera: 1024
/// points spread over all mirrors together by area (stratified, R2 low-discrepancy inside each
/// triangle), 2 reflected directions each, uniform on the hemisphere of each side of the mirror
/// a viewer can be on (not a side whose normal ray starts inside a solid or meets a surface
/// within 1 % of the mirror's size). `viewDependent` instead keeps the points the scene camera
/// sees, each with its reflected view ray.
///
/// Answering. A probe at P answers a segment when each of its 17 sample points X (16 intervals,
/// origin and end included) lies within the first `layers` surfaces seen from P: the open line
/// P -> X crosses fewer than `layers` non-mirror surfaces (probes do not store mirrors) — and
/// the surface the segment ends on is not within 2 texels of a depth jump (over 5 %) on its
/// layer as P sees it, since the walk trusts no hit next to a silhouette. With layers = 1 this
/// is "the whole segment in the probe's direct view", away from silhouettes.
///
/// Candidates, kept only in free space: not inside closed geometry (most of 26 fixed rays'
/// first hits are back faces) and at least 8 texel footprints of the probes' resolution (1/32 of
/// the median distance it sees at 512²) from the nearest non-mirror surface; mirrors are no
/// obstacle. They
/// are the mirrors' bounds centres and their union's, points at 35 % and 70 % along 48 of the
/// segments, and a regular lattice of about 216 points over the mirrors' union bounds expanded
/// 1.5 times (wider until some point is free, for a mirror shut in a box).
///
/// Choice. Greedy: each round adds the candidate that answers the most segments not yet
/// answered; among equals, the one answering the most of them directly, then the first. It
/// stops at `budget` probes, or when the next would add no more than 0.2 % of the segments, so
/// mirrors near each other share probes and a scene may get fewer than `budget`. What is left
/// of the budget then goes to precision: a second greedy pass, with the same stop, over the
/// answers that would also pass the walk's precision rule (a hit the texel planes place within
/// 1 % of the segment's length, emulated one texel off the end in four directions), counting
/// only segments no probe so far answers precisely: a short segment that ends at a crease needs
/// a probe close by. (Candidates
/// are screened on a quarter of the segments; the screen's picks and its best 48 are scored on
/// all.) Returns at least one probe when the scene has a mirror, none when it has none.
/// Deterministic (no random numbers); the camera moves no probe unless `viewDependent`.
/// About 0.1-0.4 s for the built-in scenes on 2 cores. Throws Error(Usage) for budget or layers
/// below 1.
std::vector<glm::vec3> placeProbes(const Scene& scene, const ProbePlacementOptions& options = {});

}  // namespace cubetrace
