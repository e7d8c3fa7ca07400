// The built-in scenes and the mesh builder, without GL: the invariants every pass relies on
// (finite data, unit normals, indices in range, no degenerate or back-to-front triangles),
// and that each scene's default camera and probe are placed where they see their mirror.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include <cubetrace/scene.h>

#include "scene/builtin_scenes.h"
#include "scene/mesh_builder.h"

namespace cubetrace {
namespace {

// Built once per test binary: the dense scene's million triangles are worth not rebuilding
// for every test that reads it.
const Scene& builtinScene(const std::string& name) {
    static std::map<std::string, Scene> cache;
    auto it = cache.find(name);
    if (it == cache.end()) {
        std::optional<Scene> scene = makeBuiltinScene(name);
        if (!scene) throw std::runtime_error("no built-in scene " + name);
        it = cache.emplace(name, std::move(*scene)).first;
    }
    return it->second;
}

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool finite(const glm::vec2& v) { return std::isfinite(v.x) && std::isfinite(v.y); }

// Möller & Trumbore 1997, in double so grazing rays at a million triangles stay exact enough;
// both faces count, since an occluder's back face hides a mirror as well as its front.
std::optional<double> intersectTriangle(const glm::dvec3& origin, const glm::dvec3& dir, const glm::dvec3& a,
                                        const glm::dvec3& b, const glm::dvec3& c) {
    const glm::dvec3 e1 = b - a, e2 = c - a;
    const glm::dvec3 p = glm::cross(dir, e2);
    const double det = glm::dot(e1, p);
    if (std::abs(det) < 1e-18) return std::nullopt;
    const double inv = 1.0 / det;
    const glm::dvec3 s = origin - a;
    const double u = glm::dot(s, p) * inv;
    if (u < 0.0 || u > 1.0) return std::nullopt;
    const glm::dvec3 q = glm::cross(s, e1);
    const double v = glm::dot(dir, q) * inv;
    if (v < 0.0 || u + v > 1.0) return std::nullopt;
    const double t = glm::dot(e2, q) * inv;
    if (t <= 1e-6) return std::nullopt;
    return t;
}

// Index of the mesh the ray first hits, by brute force over every world-space triangle.
std::optional<std::size_t> firstHitMesh(const Scene& scene, glm::vec3 origin, glm::vec3 direction) {
    const glm::dvec3 o(origin), d(glm::normalize(direction));
    double best = std::numeric_limits<double>::infinity();
    std::optional<std::size_t> hit;
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        const Mesh& mesh = scene.meshes[m];
        const std::vector<glm::vec3> world = worldPositions(mesh);
        for (std::size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
            const auto t = intersectTriangle(o, d, glm::dvec3(world[mesh.indices[i]]), glm::dvec3(world[mesh.indices[i + 1]]),
                                             glm::dvec3(world[mesh.indices[i + 2]]));
            if (t && *t < best) {
                best = *t;
                hit = m;
            }
        }
    }
    return hit;
}

std::size_t firstMirror(const Scene& scene) {
    for (std::size_t m = 0; m < scene.meshes.size(); ++m)
        if (scene.isMirror(scene.meshes[m])) return m;
    return scene.meshes.size();
}

// A square viewport is the narrowest the tools render, so a mirror inside its frustum is
// inside every landscape frame too.
glm::mat4 clipFromWorld(const Camera& camera) {
    return glm::perspective(glm::radians(camera.fovYDegrees), 1.0f, 0.05f, 1000.0f) *
           glm::lookAt(camera.position, camera.target, camera.up);
}

std::string paramName(const testing::TestParamInfo<std::string>& info) {
    std::string s = info.param;
    std::replace(s.begin(), s.end(), '-', '_');
    return s;
}

std::vector<std::string> builtinNames() {
    std::vector<std::string> names;
    for (const BuiltinSceneInfo& info : builtinScenes()) names.emplace_back(info.name);
    return names;
}

// ---- every built-in scene ---------------------------------------------------------------------

class BuiltinSceneTest : public testing::TestWithParam<std::string> {
protected:
    const Scene& scene() const { return builtinScene(GetParam()); }
};

TEST_P(BuiltinSceneTest, BuildsAndValidates) {
    const Scene& s = scene();
    EXPECT_EQ(s.name, GetParam());
    EXPECT_NO_THROW(validateScene(s));
    std::set<std::string> names;
    for (const Mesh& mesh : s.meshes) EXPECT_TRUE(names.insert(mesh.name).second) << "duplicate mesh name " << mesh.name;
    for (const Mesh& mesh : s.meshes) EXPECT_FALSE(mesh.name.empty());
}

TEST_P(BuiltinSceneTest, VertexDataIsFiniteWithUnitNormals) {
    for (const Mesh& mesh : scene().meshes) {
        ASSERT_EQ(mesh.normals.size(), mesh.positions.size()) << mesh.name;
        ASSERT_EQ(mesh.uvs.size(), mesh.positions.size()) << mesh.name;
        int bad = 0;
        for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
            const bool ok = finite(mesh.positions[i]) && finite(mesh.normals[i]) && finite(mesh.uvs[i]) &&
                            // float rounding of a normalised vector is a few ulp; 1e-5 is far above it.
                            std::abs(glm::length(mesh.normals[i]) - 1.0f) < 1e-5f &&
                            // uvs stay in [0, 1] so no texture wrap mode is assumed.
                            mesh.uvs[i].x >= 0.0f && mesh.uvs[i].x <= 1.0f && mesh.uvs[i].y >= 0.0f && mesh.uvs[i].y <= 1.0f;
            if (!ok && bad++ < 3) ADD_FAILURE() << mesh.name << ": vertex " << i << " is non-finite, has a non-unit normal or uv outside [0, 1]";
        }
    }
}

TEST_P(BuiltinSceneTest, TrianglesAreInRangeNonDegenerateAndFrontFacing) {
    for (const Mesh& mesh : scene().meshes) {
        ASSERT_EQ(mesh.indices.size() % 3, 0u) << mesh.name;
        ASSERT_GT(mesh.indices.size(), 0u) << mesh.name;
        for (std::uint32_t i : mesh.indices) ASSERT_LT(i, mesh.positions.size()) << mesh.name;
        const std::vector<glm::vec3> world = worldPositions(mesh);
        int bad = 0;
        for (std::size_t t = 0; t < mesh.indices.size(); t += 3) {
            const std::uint32_t a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
            const glm::dvec3 wa(world[a]), wb(world[b]), wc(world[c]);
            const double twiceArea = glm::length(glm::cross(wb - wa, wc - wa));
            const double longest = std::max({glm::length(wb - wa), glm::length(wc - wb), glm::length(wa - wc)});
            // Sphere pole triangles are the thinnest by design, twice-area / longest^2 about
            // 0.05 at 128 segments; 1e-4 rejects slivers and zero areas, never those.
            const bool nonDegenerate = longest > 1e-6 && twiceArea > 1e-4 * longest * longest;
            // Counter-clockwise front faces: the object-space geometric normal points the way
            // the vertex normals do.
            const glm::vec3 geometric = glm::cross(mesh.positions[b] - mesh.positions[a], mesh.positions[c] - mesh.positions[a]);
            const bool frontFacing = glm::dot(geometric, mesh.normals[a] + mesh.normals[b] + mesh.normals[c]) > 0.0f;
            if ((!nonDegenerate || !frontFacing) && bad++ < 3)
                ADD_FAILURE() << mesh.name << ": triangle " << t / 3 << (nonDegenerate ? " winds against its normals" : " is degenerate");
        }
    }
}

TEST_P(BuiltinSceneTest, HasAMirrorAndLeavesItsProbesToAutomaticPlacement) {
    // A built-in scene shows the method at its best: the scene-wide automatic placement picks
    // its probes (docs/tracing.md, "Probe placement"), so it brings none of its own.
    const Scene& s = scene();
    ASSERT_GE(s.mirrorCount(), 1u);
    EXPECT_TRUE(s.probes.empty());
}

TEST_P(BuiltinSceneTest, DefaultCameraSeesTheMirrorLarge) {
    const Scene& s = scene();
    const std::size_t mirror = firstMirror(s);
    ASSERT_LT(mirror, s.meshes.size());
    const Mesh& mesh = s.meshes[mirror];
    const glm::vec3 centre = s.worldBounds(mesh).center();
    const std::vector<glm::vec3> world = worldPositions(mesh);

    // Aim at the mirror's visual centre: the centroid of the mirror triangle seen closest to
    // the direction of its bounds' centre. For a sphere or a panel that is the point where the
    // line to the centre meets the surface; the torus' centre is its hole, and this picks a
    // point on the inner rim instead. A centroid, not a vertex, so the ray cannot slip between
    // the triangles that share a corner.
    const glm::vec3 toCentre = glm::normalize(centre - s.camera.position);
    glm::vec3 aim = centre;
    float bestCos = -2.0f;
    for (std::size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
        const glm::vec3 c = (world[mesh.indices[i]] + world[mesh.indices[i + 1]] + world[mesh.indices[i + 2]]) / 3.0f;
        const float cosine = glm::dot(glm::normalize(c - s.camera.position), toCentre);
        if (cosine > bestCos) {
            bestCos = cosine;
            aim = c;
        }
    }
    const std::optional<std::size_t> hit = firstHitMesh(s, s.camera.position, aim - s.camera.position);
    ASSERT_TRUE(hit.has_value()) << "the ray toward the mirror's centre hits nothing";
    EXPECT_EQ(s.meshes[*hit].name, mesh.name) << "the ray toward the mirror's centre first hits " << s.meshes[*hit].name;

    const glm::mat4 clip = clipFromWorld(s.camera);
    const glm::vec4 c = clip * glm::vec4(centre, 1.0f);
    ASSERT_GT(c.w, 0.0f) << "the mirror is behind the camera";
    EXPECT_LT(std::abs(c.x / c.w), 1.0f);
    EXPECT_LT(std::abs(c.y / c.w), 1.0f);

    // "Large in frame": the mirror's vertices span at least a third of the square frame's
    // width or height (NDC extent 2/3), the least any scene here should show of its subject.
    glm::vec2 lo(std::numeric_limits<float>::infinity()), hi(-std::numeric_limits<float>::infinity());
    for (const glm::vec3& p : world) {
        const glm::vec4 q = clip * glm::vec4(p, 1.0f);
        if (q.w <= 0.0f) continue;
        const glm::vec2 ndc = glm::clamp(glm::vec2(q) / q.w, glm::vec2(-1.0f), glm::vec2(1.0f));
        lo = glm::min(lo, ndc);
        hi = glm::max(hi, ndc);
    }
    EXPECT_GT(std::max(hi.x - lo.x, hi.y - lo.y), 2.0f / 3.0f);
}

INSTANTIATE_TEST_SUITE_P(AllBuiltinScenes, BuiltinSceneTest, testing::ValuesIn(builtinNames()), paramName);

// ---- the list and individual scenes --------------------------------------------------------------

TEST(BuiltinScenesTest, ListsTheScenesInOrder) {
    const std::vector<std::string> expected = {"sphere-room", "torus", "panel", "occluders", "planar", "dense", "orbit", "trim"};
    EXPECT_EQ(builtinNames(), expected);
    for (const BuiltinSceneInfo& info : builtinScenes()) EXPECT_FALSE(info.description.empty()) << info.name;
}

TEST(BuiltinScenesTest, UnknownNameGivesNullopt) {
    EXPECT_FALSE(makeBuiltinScene("nope").has_value());
    EXPECT_FALSE(makeBuiltinScene("").has_value());
    EXPECT_FALSE(makeBuiltinScene("Sphere-Room").has_value());
}

TEST(BuiltinScenesTest, DenseHasAboutAMillionTriangles) {
    const std::size_t n = builtinScene("dense").triangleCount();
    EXPECT_GE(n, builtin::kDenseMinTriangles);
    EXPECT_LE(n, builtin::kDenseMaxTriangles);
}

TEST(BuiltinScenesTest, SphereRoomMatchesItsConstants) {
    const Scene& s = builtinScene("sphere-room");
    const auto it = std::find_if(s.meshes.begin(), s.meshes.end(),
                                 [](const Mesh& m) { return m.name == builtin::kSphereRoomMirrorName; });
    ASSERT_NE(it, s.meshes.end());
    ASSERT_TRUE(s.isMirror(*it));
    const Bounds b = s.worldBounds(*it);
    EXPECT_NEAR(glm::length(b.center() - builtin::kSphereRoomSphereCenter), 0.0f, 1e-5f);
    EXPECT_NEAR(0.5f * b.extent().y, builtin::kSphereRoomSphereRadius, 1e-5f);
    // Closed and outward-facing: its centre is inside it.
    EXPECT_NEAR(windingNumber(*it, builtin::kSphereRoomSphereCenter), 1.0f, 1e-3f);
    const Bounds room = s.worldBounds();
    EXPECT_NEAR(room.min.y, builtin::kSphereRoomFloorY, 1e-5f);
    EXPECT_NEAR(glm::length(room.center() - builtin::kSphereRoomCenter), 0.0f, 1e-5f);
}

// Fraction of texels where the two images differ by more than 16 of 255 in some channel.
double differingFraction(const Texture& a, const Texture& b, bool flipX = false, bool flipY = false) {
    std::size_t differing = 0;
    for (int y = 0; y < a.height; ++y) {
        for (int x = 0; x < a.width; ++x) {
            const int bx = flipX ? b.width - 1 - x : x, by = flipY ? b.height - 1 - y : y;
            const std::uint8_t* pa = &a.rgba[std::size_t(y * a.width + x) * 4];
            const std::uint8_t* pb = &b.rgba[std::size_t(by * b.width + bx) * 4];
            for (int ch = 0; ch < 3; ++ch) {
                if (std::abs(int(pa[ch]) - int(pb[ch])) > 16) {
                    ++differing;
                    break;
                }
            }
        }
    }
    return double(differing) / double(a.width * a.height);
}

TEST(BuiltinScenesTest, RoomTexturesAreDistinctAndAsymmetric) {
    const Scene& s = builtinScene("sphere-room");
    std::vector<const Texture*> textures;
    for (std::string_view name : builtin::kRoomWallNames) {
        const auto it = std::find_if(s.meshes.begin(), s.meshes.end(), [&](const Mesh& m) { return m.name == name; });
        ASSERT_NE(it, s.meshes.end()) << name;
        const int t = s.materials.at(it->material).texture;
        ASSERT_GE(t, 0) << name << " has no texture";
        textures.push_back(&s.textures.at(std::size_t(t)));
    }
    // Thresholds: a wrong wall or a flipped one must change a large part of the picture, not
    // a few texels; 20 % of texels by more than 16 levels is far beyond any filtering blur.
    for (std::size_t i = 0; i < textures.size(); ++i) {
        const Texture& t = *textures[i];
        ASSERT_EQ(t.rgba.size(), std::size_t(t.width * t.height * 4));
        EXPECT_GT(differingFraction(t, t, true, false), 0.2) << builtin::kRoomWallNames[i] << " is symmetric under a horizontal flip";
        EXPECT_GT(differingFraction(t, t, false, true), 0.2) << builtin::kRoomWallNames[i] << " is symmetric under a vertical flip";
        for (std::size_t j = i + 1; j < textures.size(); ++j) {
            ASSERT_EQ(textures[j]->width, t.width);
            EXPECT_GT(differingFraction(t, *textures[j]), 0.2)
                << builtin::kRoomWallNames[i] << " and " << builtin::kRoomWallNames[j] << " look alike";
        }
    }
}

TEST(BuiltinScenesTest, FallbackTextureIsAMagentaBlackChecker) {
    const Texture t = fallbackTexture("missing.png");
    EXPECT_EQ(t.name, "missing.png");
    ASSERT_EQ(t.width, 64);
    ASSERT_EQ(t.height, 64);
    ASSERT_EQ(t.rgba.size(), 64u * 64u * 4u);
    const auto texel = [&](int x, int y) {
        const std::uint8_t* p = &t.rgba[std::size_t(y * 64 + x) * 4];
        return glm::ivec4(p[0], p[1], p[2], p[3]);
    };
    const glm::ivec4 magenta(255, 0, 255, 255), black(0, 0, 0, 255);
    EXPECT_EQ(texel(0, 0), magenta);
    EXPECT_EQ(texel(7, 7), magenta);
    EXPECT_EQ(texel(8, 0), black);
    EXPECT_EQ(texel(0, 8), black);
    EXPECT_EQ(texel(8, 8), magenta);
    EXPECT_EQ(texel(63, 63), magenta);
}

// ---- mesh builder --------------------------------------------------------------------------------

// Every triangle counter-clockwise seen from its normals' side, none degenerate.
void expectFrontFacing(const Mesh& mesh) {
    for (std::size_t t = 0; t < mesh.indices.size(); t += 3) {
        const glm::vec3 a = mesh.positions[mesh.indices[t]], b = mesh.positions[mesh.indices[t + 1]],
                        c = mesh.positions[mesh.indices[t + 2]];
        const glm::vec3 n = mesh.normals[mesh.indices[t]] + mesh.normals[mesh.indices[t + 1]] + mesh.normals[mesh.indices[t + 2]];
        ASSERT_GT(glm::dot(glm::cross(b - a, c - a), n), 0.0f) << mesh.name << " triangle " << t / 3;
    }
}

TEST(MeshBuilderTest, UvSphereLiesOnTheSphereWithRadialNormals) {
    const float r = 1.5f;
    const Mesh m = makeUvSphere(r, 32, 16);
    // The two pole rows have one triangle per segment, the rest two.
    EXPECT_EQ(m.triangleCount(), std::size_t(32 * 2 * (16 - 2) + 2 * 32));
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        // Positions are radius * normal, so both hold to float rounding (a few ulp).
        EXPECT_NEAR(glm::length(m.positions[i]), r, 1e-5f * r);
        EXPECT_LT(glm::length(m.normals[i] - m.positions[i] / r), 1e-6f);
    }
    expectFrontFacing(m);
    // Closed, outward: winding number 1 inside, 0 outside.
    EXPECT_NEAR(windingNumber(m, glm::vec3(0.2f, -0.3f, 0.1f)), 1.0f, 1e-4f);
    EXPECT_NEAR(windingNumber(m, glm::vec3(0.0f, 0.0f, 2.0f * r)), 0.0f, 1e-4f);
    // v = 0 at the north pole, u grows eastward seen from +Z (toward +X).
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        if (m.uvs[i].y == 0.0f) {
            EXPECT_EQ(m.positions[i].y, r);
        }
    }
}

TEST(MeshBuilderTest, BoxIsFlatShadedWithOutwardNormals) {
    const glm::vec3 he(0.5f, 1.0f, 2.0f);
    const Mesh m = makeBox(he);
    EXPECT_EQ(m.positions.size(), 24u);
    EXPECT_EQ(m.triangleCount(), 12u);
    for (std::size_t t = 0; t < m.indices.size(); t += 3) {
        const glm::vec3 a = m.positions[m.indices[t]], b = m.positions[m.indices[t + 1]], c = m.positions[m.indices[t + 2]];
        const glm::vec3 centroid = (a + b + c) / 3.0f;
        const glm::vec3 n = m.normals[m.indices[t]];
        EXPECT_GT(glm::dot(centroid, n), 0.0f) << "triangle " << t / 3 << " faces inward";
        // Flat: every vertex normal is the face's geometric normal.
        const glm::vec3 g = glm::normalize(glm::cross(b - a, c - a));
        for (int k = 0; k < 3; ++k) EXPECT_LT(glm::length(m.normals[m.indices[t + std::size_t(k)]] - g), 1e-6f);
    }
    for (const glm::vec3& p : m.positions) EXPECT_EQ(glm::abs(p), he);
    EXPECT_NEAR(windingNumber(m, glm::vec3(0.0f)), 1.0f, 1e-4f);
}

TEST(MeshBuilderTest, RoomFacesInwardWithUprightTextures) {
    const glm::vec3 he(5.0f, 3.0f, 4.0f);
    const std::array<Mesh, kRoomWallCount> room = makeRoom(he);
    for (int w = 0; w < kRoomWallCount; ++w) {
        const Mesh& m = room[std::size_t(w)];
        EXPECT_EQ(m.name, roomWallName(RoomWall(w)));
        EXPECT_EQ(m.name, builtin::kRoomWallNames[std::size_t(w)]);
        ASSERT_EQ(m.positions.size(), 4u);
        ASSERT_EQ(m.triangleCount(), 2u);
        expectFrontFacing(m);
        const glm::vec3 n = m.normals[0];
        glm::vec3 centroid(0.0f);
        for (const glm::vec3& p : m.positions) centroid += p / 4.0f;
        EXPECT_LT(glm::dot(centroid, n), 0.0f) << m.name << " faces outward";
        // Corners exactly at the box corners, so neighbouring walls meet without a crack.
        for (const glm::vec3& p : m.positions) EXPECT_EQ(glm::abs(p), he) << m.name;

        // Seen from inside (looking along -n): v = 0 along the top edge, u grows to the right.
        const bool horizontal = std::abs(n.y) > 0.5f;
        const glm::vec3 up = horizontal ? glm::vec3(0.0f, 0.0f, -1.0f) : glm::vec3(0.0f, 1.0f, 0.0f);
        const glm::vec3 right = glm::cross(-n, up);
        for (std::size_t i = 0; i < 4; ++i) {
            const float expectedU = glm::dot(m.positions[i], right) > 0.0f ? 1.0f : 0.0f;
            const float expectedV = glm::dot(m.positions[i], up) > 0.0f ? 0.0f : 1.0f;
            EXPECT_EQ(m.uvs[i], glm::vec2(expectedU, expectedV)) << m.name << " vertex " << i;
        }
    }
    // All six walls together are one closed inward surface: winding number -1 inside.
    Mesh all;
    for (const Mesh& m : room) {
        const auto base = std::uint32_t(all.positions.size());
        all.positions.insert(all.positions.end(), m.positions.begin(), m.positions.end());
        for (std::uint32_t i : m.indices) all.indices.push_back(base + i);
    }
    EXPECT_NEAR(windingNumber(all, glm::vec3(1.0f, -0.5f, 2.0f)), -1.0f, 1e-4f);
}

TEST(MeshBuilderTest, TorusLiesOnItsTube) {
    const float major = 1.2f, minor = 0.45f;
    const Mesh m = makeTorus(major, minor, 24, 12);
    EXPECT_EQ(m.triangleCount(), std::size_t(2 * 24 * 12));
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        const glm::vec3 p = m.positions[i];
        const glm::vec3 ring = major * glm::normalize(glm::vec3(p.x, 0.0f, p.z));
        EXPECT_NEAR(glm::length(p - ring), minor, 1e-5f);
        EXPECT_LT(glm::length(m.normals[i] - (p - ring) / minor), 1e-5f);
    }
    expectFrontFacing(m);
    EXPECT_NEAR(windingNumber(m, glm::vec3(major, 0.0f, 0.0f)), 1.0f, 1e-4f);
    EXPECT_NEAR(windingNumber(m, glm::vec3(0.0f)), 0.0f, 1e-4f);
}

TEST(MeshBuilderTest, CappedCylinderIsClosed) {
    const Mesh m = makeCylinder(0.3f, 1.2f, 32, true);
    EXPECT_EQ(m.triangleCount(), std::size_t(2 * 32 + 2 * 32));
    expectFrontFacing(m);
    for (const glm::vec3& p : m.positions) {
        EXPECT_LE(std::abs(p.y), 0.6f);
        EXPECT_LE(glm::length(glm::vec2(p.x, p.z)), 0.3f + 1e-6f);
    }
    EXPECT_NEAR(windingNumber(m, glm::vec3(0.05f, 0.2f, 0.0f)), 1.0f, 1e-4f);
    const Mesh open = makeCylinder(0.3f, 1.2f, 32, false);
    EXPECT_EQ(open.triangleCount(), std::size_t(2 * 32));
    expectFrontFacing(open);
}

TEST(MeshBuilderTest, QuadFacesUpWithNorthAtTheTop) {
    const Mesh m = makeQuad(2.0f, 3.0f);
    ASSERT_EQ(m.positions.size(), 4u);
    EXPECT_EQ(m.triangleCount(), 2u);
    expectFrontFacing(m);
    for (std::size_t i = 0; i < 4; ++i) {
        EXPECT_EQ(m.normals[i], glm::vec3(0.0f, 1.0f, 0.0f));
        EXPECT_EQ(m.positions[i].y, 0.0f);
        EXPECT_EQ(std::abs(m.positions[i].x), 1.0f);
        EXPECT_EQ(std::abs(m.positions[i].z), 1.5f);
        EXPECT_EQ(m.uvs[i].y, m.positions[i].z < 0.0f ? 0.0f : 1.0f);
        EXPECT_EQ(m.uvs[i].x, m.positions[i].x < 0.0f ? 0.0f : 1.0f);
    }
}

TEST(MeshBuilderTest, FreeformPanelNormalsMatchItsSurface) {
    const FreeformPanelDesc d{.columns = 64, .rows = 40};
    const Mesh m = makeFreeformPanel(d);
    EXPECT_EQ(m.triangleCount(), std::size_t(2 * 64 * 40));
    expectFrontFacing(m);
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        const glm::vec3 p = m.positions[i];
        EXPECT_NEAR(p.z, freeformPanelHeight(d, p.x, p.y), 1e-6f);
        EXPECT_GT(m.normals[i].z, 0.9f);  // gently curved: never far from facing +Z
    }
    // Analytic normals against the facets they shade: a 6 cm cell on a surface of curvature
    // under 0.5 / m turns the normal by well under 2 degrees (cos > 0.999).
    for (std::size_t t = 0; t < m.indices.size(); t += 3) {
        const glm::vec3 a = m.positions[m.indices[t]], b = m.positions[m.indices[t + 1]], c = m.positions[m.indices[t + 2]];
        const glm::vec3 g = glm::normalize(glm::cross(b - a, c - a));
        for (int k = 0; k < 3; ++k) ASSERT_GT(glm::dot(g, m.normals[m.indices[t + std::size_t(k)]]), 0.999f) << t / 3;
    }
}

TEST(MeshBuilderTest, TransformScalesThenRotatesThenTranslates) {
    const glm::mat4 m = makeTransform({.translation = {1.0f, 2.0f, 3.0f}, .rotationDegrees = {90.0f, 0.0f, 0.0f},
                                       .scale = {2.0f, 2.0f, 2.0f}});
    // +Y, scaled by 2, turned about X onto +Z, then moved.
    const glm::vec3 p(m * glm::vec4(0.0f, 1.0f, 0.0f, 1.0f));
    EXPECT_LT(glm::length(p - glm::vec3(1.0f, 2.0f, 5.0f)), 1e-5f);
}

TEST(MeshBuilderTest, TexturesAreSrgbRgba8) {
    EXPECT_EQ(encodeSrgb(0.0f), 0);
    EXPECT_EQ(encodeSrgb(1.0f), 255);
    EXPECT_NEAR(encodeSrgb(0.5f), 188, 1);  // 1.055 * 0.5^(1/2.4) - 0.055 = 0.7354
    EXPECT_EQ(encodeSrgb(-1.0f), 0);
    EXPECT_EQ(encodeSrgb(2.0f), 255);

    const Texture wall = makeWallTexture({0.7f, 0.2f, 0.1f}, 2);
    EXPECT_EQ(wall.width, 256);
    EXPECT_EQ(wall.height, 256);
    ASSERT_EQ(wall.rgba.size(), 256u * 256u * 4u);
    // Brighter at the top than at the bottom (the vertical gradient), averaged over rows.
    const auto rowMean = [&](int y) {
        double sum = 0.0;
        for (int x = 0; x < 256; ++x) sum += wall.rgba[std::size_t(y * 256 + x) * 4];
        return sum / 256.0;
    };
    EXPECT_GT(rowMean(2), rowMean(250) + 20.0);
    EXPECT_GT(differingFraction(makeWallTexture({0.7f, 0.2f, 0.1f}, 2), makeWallTexture({0.7f, 0.2f, 0.1f}, 3)), 0.0);

    const Texture checker = makeCheckerTexture({.size = 64, .cells = 4, .colorA = glm::vec3(1.0f), .colorB = glm::vec3(0.0f)});
    ASSERT_EQ(checker.rgba.size(), 64u * 64u * 4u);
    EXPECT_EQ(checker.rgba[0], 255);
    EXPECT_EQ(checker.rgba[16 * 4], 0);
    EXPECT_EQ(checker.rgba[std::size_t(16 * 64) * 4], 0);
    EXPECT_EQ(checker.rgba[std::size_t(16 * 64 + 16) * 4], 255);
}

}  // namespace
}  // namespace cubetrace
