// Which cube faces a mesh's bounds can appear in (the bake draws a mesh only into those):
// conservative against a brute-force sampling of the box, and tight for boxes seen along an axis.
#include <gtest/gtest.h>

#include "passes/probes.h"

namespace cubetrace {
namespace {

Bounds box(glm::vec3 lo, glm::vec3 hi) {
    Bounds b;
    b.extend(lo);
    b.extend(hi);
    return b;
}

// The face a direction falls on, by OpenGL's rule (major axis, ties to x then y).
int faceOf(glm::vec3 p) {
    const glm::vec3 a = glm::abs(p);
    if (a.x >= a.y && a.x >= a.z) return p.x >= 0.0f ? 0 : 1;
    if (a.y >= a.z) return p.y >= 0.0f ? 2 : 3;
    return p.z >= 0.0f ? 4 : 5;
}

TEST(ProbeFaces, BoxesAlongAnAxisReachOneFace) {
    EXPECT_EQ(cubeFacesReached(box({2, -0.5f, -0.5f}, {3, 0.5f, 0.5f}), glm::vec3(0.0f)), 1u << 0);
    EXPECT_EQ(cubeFacesReached(box({-0.5f, -3, -0.5f}, {0.5f, -2, 0.5f}), glm::vec3(0.0f)), 1u << 3);
    EXPECT_EQ(cubeFacesReached(box({-0.5f, -0.5f, -3}, {0.5f, 0.5f, -2}), glm::vec3(0.0f)), 1u << 5);
    // Seen from elsewhere, the same box lies along another axis.
    EXPECT_EQ(cubeFacesReached(box({2, -0.5f, -0.5f}, {3, 0.5f, 0.5f}), glm::vec3(2.5f, -5.0f, 0.0f)), 1u << 2);
}

TEST(ProbeFaces, ABoxAroundTheCentreReachesEveryFace) {
    EXPECT_EQ(cubeFacesReached(box({-1, -1, -1}, {1, 1, 1}), glm::vec3(0.2f, 0.0f, -0.3f)), 63u);
    EXPECT_EQ(cubeFacesReached(Bounds{}, glm::vec3(0.0f)), 0u);  // an empty mesh: nothing to draw
}

TEST(ProbeFaces, NeverMissesAFaceTheBoxIsSeenIn) {
    // Boxes of all sizes and places: every sampled point's face must be in the mask.
    const glm::vec3 centers[] = {{3, 1, 0.5f}, {-1, 2, 2}, {0.2f, -0.1f, 4}, {1, 1, 1}, {-2, -2, 0.1f}, {0, 0.3f, -1}};
    const float sizes[] = {0.1f, 0.8f, 2.5f};
    for (const glm::vec3& c : centers)
        for (float h : sizes) {
            const Bounds b = box(c - glm::vec3(h), c + glm::vec3(h * 0.6f, h, h * 1.3f));
            const std::uint32_t mask = cubeFacesReached(b, glm::vec3(0.0f));
            for (int i = 0; i <= 8; ++i)
                for (int j = 0; j <= 8; ++j)
                    for (int k = 0; k <= 8; ++k) {
                        const glm::vec3 p = glm::mix(b.min, b.max, glm::vec3(i, j, k) / 8.0f);
                        if (p == glm::vec3(0.0f)) continue;
                        EXPECT_NE(mask & (1u << faceOf(p)), 0u) << "face " << faceOf(p) << " of box at " << c.x << "," << c.y << "," << c.z;
                    }
        }
}

}  // namespace
}  // namespace cubetrace
