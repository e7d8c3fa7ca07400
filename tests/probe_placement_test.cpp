// Automatic probe placement without GL: the scene-wide budget, free space (no probe inside a
// closed mesh), independence from the camera, determinism, and that the probes chosen answer
// the reflected rays of sphere-room as an independent brute-force check (ReferenceTracer) counts,
// and that a budget the coverage leaves goes to the precision of short segments (trim).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include <cubetrace/error.h>
#include <cubetrace/scene.h>

#include "probe_placement.h"
#include "reference/embree_tracer.h"
#include "scene/builtin_scenes.h"
#include "scene/mesh_builder.h"

namespace cubetrace {
namespace {

Scene builtin(const std::string& name) {
    std::optional<Scene> s = makeBuiltinScene(name);
    if (!s) throw std::runtime_error("no built-in scene " + name);
    return std::move(*s);
}

void addMesh(Scene& s, Mesh mesh, const std::string& name, bool mirror, glm::vec3 at) {
    Material m;
    m.name = name;
    m.mirror = mirror;
    s.materials.push_back(m);
    mesh.name = name;
    mesh.material = int(s.materials.size()) - 1;
    mesh.worldFromObject = makeTransform({.translation = at});
    s.meshes.push_back(std::move(mesh));
}

/// A closed room 10 x 6 x 10 m centred on the origin, camera inside it.
Scene room() {
    Scene s;
    s.name = "placement-room";
    std::array<Mesh, kRoomWallCount> walls = makeRoom({5.0f, 3.0f, 5.0f});
    for (int i = 0; i < kRoomWallCount; ++i) addMesh(s, std::move(walls[std::size_t(i)]), roomWallName(RoomWall(i)), false, {});
    s.camera = {.position = {0.5f, 1.0f, 4.0f}, .target = {0.0f, 0.0f, 0.0f}};
    return s;
}

bool inRoom(glm::vec3 p) { return std::abs(p.x) < 5.0f && std::abs(p.y) < 3.0f && std::abs(p.z) < 5.0f; }

TEST(ProbePlacement, BudgetIsForTheWholeScene) {
    // 20 small mirror spheres on a 5 x 4 grid: one budget for all of them, not one probe each.
    Scene s = room();
    for (int i = 0; i < 20; ++i)
        addMesh(s, makeUvSphere(0.2f, 16, 8), "mirror-" + std::to_string(i), true,
                {-2.0f + float(i % 5), -1.0f + 0.6f * float(i / 5), -1.0f + 0.5f * float(i % 3)});
    validateScene(s);
    for (int budget : {1, 4}) {
        const std::vector<glm::vec3> probes = placeProbes(s, {.budget = budget, .layers = 4});
        ASSERT_GE(probes.size(), 1u) << "budget " << budget;
        EXPECT_LE(probes.size(), std::size_t(budget));
        for (const glm::vec3& p : probes) EXPECT_TRUE(inRoom(p)) << p.x << " " << p.y << " " << p.z;
    }
}

TEST(ProbePlacement, NoProbeInsideAClosedMesh) {
    // A large closed box with a mirror sphere against its side (a probe at the old place, the
    // mirror's centre, would be fine; one inside the box would not), and a second scene with
    // the mirror inside the box, where every place near the mirror is inside the box.
    for (const glm::vec3 mirrorAt : {glm::vec3(1.9f, 0.0f, 0.0f), glm::vec3(0.0f, 0.0f, 0.0f)}) {
        Scene s = room();
        addMesh(s, makeBox({1.5f, 1.5f, 1.5f}), "block", false, {});
        addMesh(s, makeUvSphere(0.4f, 32, 16), "mirror", true, mirrorAt);
        validateScene(s);
        const Mesh& block = s.meshes[kRoomWallCount];
        for (int layers : {1, 4}) {
            const std::vector<glm::vec3> probes = placeProbes(s, {.budget = 4, .layers = layers});
            ASSERT_GE(probes.size(), 1u);
            for (const glm::vec3& p : probes) {
                SCOPED_TRACE("mirror at x = " + std::to_string(mirrorAt.x) + ", layers " + std::to_string(layers));
                EXPECT_LT(windingNumber(block, p), 0.5f) << p.x << " " << p.y << " " << p.z;
                EXPECT_TRUE(inRoom(p));
                // Clear of the block's faces, not against them.
                const glm::vec3 q = glm::abs(p);
                EXPECT_GT(std::max({q.x, q.y, q.z}), 1.5f + 0.02f) << p.x << " " << p.y << " " << p.z;
            }
        }
    }
}

TEST(ProbePlacement, AMeshMirroredByItsTransformIsStillClosed) {
    // A negative determinant turns the winding (glTF's front faces are then the clockwise ones):
    // the box must still be a solid to the placement, and its winding number 1 inside.
    Scene s = room();
    addMesh(s, makeBox({1.5f, 1.5f, 1.5f}), "block", false, {});
    s.meshes.back().worldFromObject = glm::scale(glm::mat4(1.0f), glm::vec3(-1.0f, 1.0f, 1.0f));
    addMesh(s, makeUvSphere(0.4f, 32, 16), "mirror", true, {0.0f, 0.0f, 0.0f});
    validateScene(s);
    const Mesh& block = s.meshes[kRoomWallCount];
    EXPECT_NEAR(windingNumber(block, glm::vec3(0.2f, 0.1f, 0.0f)), 1.0f, 1e-3f);
    EXPECT_NEAR(windingNumber(block, glm::vec3(2.5f, 0.1f, 0.0f)), 0.0f, 1e-3f);
    const std::vector<glm::vec3> probes = placeProbes(s, {.budget = 4, .layers = 4});
    ASSERT_GE(probes.size(), 1u);
    for (const glm::vec3& p : probes) {
        const glm::vec3 q = glm::abs(p);
        EXPECT_GT(std::max({q.x, q.y, q.z}), 1.5f + 0.02f) << p.x << " " << p.y << " " << p.z;
    }
}

TEST(ProbePlacement, TheCameraDoesNotMoveTheProbes) {
    Scene a = builtin("orbit");
    Scene b = a;
    b.camera.position = {-3.0f, 0.5f, -4.0f};
    b.camera.target = {1.0f, 2.0f, 0.0f};
    EXPECT_EQ(placeProbes(a), placeProbes(b));
    // The view-dependent mode is the one that may differ; it still keeps the budget.
    EXPECT_LE(placeProbes(b, {.viewDependent = true}).size(), 4u);
}

TEST(ProbePlacement, IsDeterministic) {
    const Scene s = builtin("torus");
    EXPECT_EQ(placeProbes(s), placeProbes(s));
    EXPECT_EQ(placeProbes(s, {.layers = 1}), placeProbes(s, {.layers = 1}));
}

TEST(ProbePlacement, OneAndFourLayersGiveValidPlacements) {
    const Scene s = builtin("occluders");
    const Bounds bounds = s.worldBounds();
    for (int layers : {1, 4}) {
        const std::vector<glm::vec3> probes = placeProbes(s, {.budget = 4, .layers = layers});
        ASSERT_GE(probes.size(), 1u) << "layers " << layers;
        EXPECT_LE(probes.size(), 4u);
        for (const glm::vec3& p : probes) {
            EXPECT_TRUE(bounds.contains(p));
            for (const Mesh& mesh : s.meshes)  // pillars and other closed props
                if (!s.isMirror(mesh) && s.worldBounds(mesh).contains(p)) {
                    EXPECT_LT(windingNumber(mesh, p), 0.5f) << mesh.name;
                }
        }
    }
}

TEST(ProbePlacement, NoMirrorNoProbeAndBadOptionsAreUsageErrors) {
    EXPECT_TRUE(placeProbes(room()).empty());
    const Scene s = builtin("planar");
    EXPECT_EQ(placeProbes(s, {.budget = 1}).size(), 1u);
    try {
        placeProbes(s, {.budget = 0});
        FAIL() << "budget 0 accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Usage);
    }
}

// Independent of the placement's own code: ReferenceTracer, mirrors skipped, a fixed-seed
// generator for the rays, 16 sample points per segment instead of 8.
int crossings(const ReferenceTracer& tracer, const Scene& scene, glm::vec3 from, glm::vec3 to, int limit) {
    const float len = glm::length(to - from);
    const glm::vec3 d = (to - from) / len;
    int count = 0;
    float t = 0.0f;
    SurfaceHit hit;
    while (count < limit && tracer.intersect(from + d * (t + 1e-4f), d, hit)) {
        t += 1e-4f + hit.t;
        if (t >= len - 1e-4f) break;
        if (!scene.isMirror(scene.meshes[hit.mesh])) ++count;
    }
    return count;
}

double answeredShare(const Scene& scene, const std::vector<glm::vec3>& probes, int layers) {
    const ReferenceTracer tracer(scene);
    std::mt19937 rng(12);
    std::normal_distribution<float> gauss;
    int answered = 0, total = 0;
    for (int i = 0; i < 300; ++i) {
        const glm::vec3 n = glm::normalize(glm::vec3(gauss(rng), gauss(rng), gauss(rng)));
        glm::vec3 d = glm::normalize(glm::vec3(gauss(rng), gauss(rng), gauss(rng)));
        if (glm::dot(d, n) < 0.0f) d = -d;
        const glm::vec3 o = builtin::kSphereRoomSphereCenter + n * (builtin::kSphereRoomSphereRadius + 1e-3f);
        SurfaceHit hit;
        if (!tracer.intersect(o, d, hit) || scene.isMirror(scene.meshes[hit.mesh])) continue;
        const glm::vec3 end = o + d * (hit.t * 0.998f);
        ++total;
        for (const glm::vec3& p : probes) {
            bool all = true;
            for (int k = 0; k <= 15 && all; ++k) all = crossings(tracer, scene, p, glm::mix(o, end, float(k) / 15.0f), layers) < layers;
            if (all) {
                ++answered;
                break;
            }
        }
    }
    return total > 0 ? double(answered) / double(total) : 0.0;
}

TEST(ProbePlacement, SpareBudgetGoesToTheSegmentsTheProbesAnswerTooCoarsely) {
    // trim's wing-mirror cap sits 3 cm beyond the ends of the cowl and the dashboard: its rays
    // toward them are 5-15 cm long and end at the boxes' edges, where the walk's precision rule
    // (a hit placed within 1 % of its segment) needs texels of a few millimetres. The first
    // pass spends 3 of the 4 probes on coverage, the nearest of them 0.83 m from the cap, where
    // those rays are unknown (1.11 % of the bench's view, probes alone); the second pass puts
    // the fourth within 0.6 m (0.34 %).
    const Scene s = builtin("trim");
    glm::vec3 cap(0.0f);
    for (const Mesh& m : s.meshes)
        if (m.name == "mirror-cap") cap = s.worldBounds(m).center();
    ASSERT_NE(cap, glm::vec3(0.0f));
    const std::vector<glm::vec3> probes = placeProbes(s, {.budget = 4, .layers = 3});
    EXPECT_EQ(probes.size(), 4u);
    float nearest = INFINITY;
    for (const glm::vec3& p : probes) nearest = std::min(nearest, glm::length(p - cap));
    EXPECT_LT(nearest, 0.6f);
    // With a budget the first pass fills, the second has nothing to add.
    EXPECT_EQ(placeProbes(s, {.budget = 2, .layers = 3}).size(), 2u);
}

TEST(ProbePlacement, SphereRoomProbesAnswerMostSegments) {
    const Scene s = builtin("sphere-room");
    for (int layers : {1, 4}) {
        const std::vector<glm::vec3> probes = placeProbes(s, {.budget = 4, .layers = layers});
        const double share = answeredShare(s, probes, layers);
        // The room is convex but for four boxes on the floor: one layer leaves the segments
        // that pass behind a box, four answer nearly all of them.
        EXPECT_GE(share, layers == 1 ? 0.9 : 0.98) << "layers " << layers << ", " << probes.size() << " probes";
    }
}

}  // namespace
}  // namespace cubetrace
