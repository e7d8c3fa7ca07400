// Automatic probe placement: where to put probes so that they see what the mirrors reflect.
#pragma once

#include <vector>

#include <cubetrace/scene.h>

namespace cubetrace {

struct ProbePlacementOptions {
    int probesPerMirror = 1;  ///< --probe-count
};

/// The rule (docs/tracing.md, "Probe placement"):
///  1. each mirror gets a probe at the centre of its world bounds (or the scene's own probes,
///     built-in default or glTF probe* nodes, when the scene has them);
///  2. with probesPerMirror > 1, more probes are chosen greedily per mirror: sample points on
///     the mirror, reflect the default camera's view there, and find (exactly, with Embree)
///     the diffuse surface each reflected ray meets. A probe can answer for such a ray when
///     the whole segment lies in its direct view (8 points along it checked). Candidates
///     around the mirror (26 directions at 0.5, 0.8, 1.1 and 1.4 half-diagonals of its bounds from
///     its centre, kept where they see the centre and stand at least 0.3 half-diagonals
///     from any diffuse surface) are scored by how many rays they can
///     answer that no chosen probe can; the best is added, until the count is reached or
///     nothing more is gained.
std::vector<glm::vec3> placeProbes(const Scene& scene, const ProbePlacementOptions& options = {});

}  // namespace cubetrace
