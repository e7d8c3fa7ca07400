// The shading twin: the GLSL shading of shaders/common/shading.glsl and its C++ twin in
// src/reference/shading.cpp give the same colour for the same surface points. The `exact`
// method shades each reflected ray's hit on the GPU, the reference shades the same hit on the
// CPU; both sample textures at level 0, bilinearly, sRGB decoded before filtering.
#include <gtest/gtest.h>

#include <cstdlib>

#include <cubetrace/compare.h>

#include "testsupport/gl_fixture.h"

namespace cubetrace {
namespace {

class ShadingTwinGlTest : public test::GlTest, public ::testing::WithParamInterface<std::string> {};

TEST_P(ShadingTwinGlTest, GpuAndCpuShadingAgreeWithin1Of255) {
    const Scene scene = loadScene(GetParam());
    const CompareResult r = compareWithReference(scene, {.width = 48, .height = 48, .method = "exact"}, {.bounces = 3});
    ASSERT_GT(r.mirrorPixels, 0u);
    ASSERT_EQ(r.hitAccuracyStrict, 1.0) << "the twin test needs both sides on the same surface points";
    // Non-mirror pixels are copied from the method's image, so the whole image compares the
    // mirror pixels only. One 8-bit step is the rounding of two independent float paths.
    int worst = 0;
    for (std::size_t i = 0; i < r.image.rgba.size(); ++i)
        if (i % 4 != 3) worst = std::max(worst, std::abs(int(r.image.rgba[i]) - int(r.reference.rgba[i])));
    EXPECT_LE(worst, 1);
}

INSTANTIATE_TEST_SUITE_P(BuiltinScenes, ShadingTwinGlTest,
                         ::testing::Values("sphere-room", "torus", "panel", "occluders", "planar"),
                         [](const auto& info) {
                             std::string name = info.param;
                             for (char& c : name)
                                 if (c == '-') c = '_';
                             return name;
                         });

}  // namespace
}  // namespace cubetrace
