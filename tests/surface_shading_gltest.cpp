// RenderOptions::surfaceShading: a host's GLSL shading replaces cubetrace's everywhere a surface
// is shaded — the probes' radiance, the exact fallback, the `exact` method and the compose of
// cubetrace's own frames — and a function that does not compile is a Usage error naming it.
#include <gtest/gtest.h>

#include <string>

#include <cubetrace/error.h>
#include <cubetrace/renderer.h>

#include "testsupport/gl_fixture.h"

namespace cubetrace {
namespace {

class SurfaceShadingGlTest : public test::GlTest {};

// Pure green of a brightness that follows the normal: nothing of cubetrace's own formula
// (which keeps the albedo's red and blue) is left.
const std::string kGreen = R"(
vec3 surfaceShading(vec3 albedo, vec3 n, vec3 position, uint material) {
    return vec3(0.0, 0.3 + 0.3 * abs(n.y), 0.0);
})";

TEST_F(SurfaceShadingGlTest, TheHostsShadingIsWhatTheReflectionsShow) {
    const Scene scene = loadScene("torus");
    for (const char* method : {"cubetrace", "exact"}) {
        RenderOptions o{.width = 64, .height = 64, .probeSize = 64, .method = method};
        o.surfaceShading = kGreen;
        Renderer r(scene, o);
        FrameStats stats;
        FrameCapture capture;
        r.renderFrame(&stats, &capture);
        const Image image = r.readImage();
        std::size_t hits = 0, green = 0, diffuse = 0, diffuseGreen = 0;
        for (int y = 0; y < o.height; ++y)
            for (int x = 0; x < o.width; ++x) {
                const std::size_t gl = std::size_t((o.height - 1 - y) * o.width + x);  // capture rows: GL order
                const std::uint8_t* p = &image.rgba[4 * std::size_t(y * o.width + x)];
                const bool isGreen = p[0] <= 1 && p[2] <= 1 && p[1] > 40;
                if (capture.position[gl].w < 0.5f) continue;  // the sky
                if (capture.normal[gl].w < 0.5f) {
                    ++diffuse;
                    diffuseGreen += isGreen;
                } else if ((capture.info[gl].y & 0xFu) == 1u && ((capture.info[gl].y >> 12) & 0xFu) + 1 < 3) {
                    // A mirror pixel whose path met a surface (a path that spent the budget of 3
                    // segments on mirrors ends black instead, as in cubetrace's own shading).
                    ++hits;
                    green += isGreen;
                }
            }
        ASSERT_GT(hits, 300u) << method;
        EXPECT_EQ(green, hits) << method << ": reflections of surfaces in the host's shading";
        EXPECT_EQ(diffuseGreen, diffuse) << method << ": the compose pass's own surfaces";
        if (std::string(method) == "cubetrace") {
            EXPECT_GT(stats.rays.fallback, 0u) << "the exact fallback answered some, and they are green too";
        }
    }
}

TEST_F(SurfaceShadingGlTest, ShadingThatDoesNotCompileIsAUsageError) {
    const Scene scene = loadScene("torus");
    RenderOptions o{.width = 16, .height = 16, .probeSize = 16};
    o.surfaceShading = "vec3 surfaceShading(vec3 albedo) { return albedo; }";  // the wrong signature
    const test::CollectGlErrors expected;  // the compiler's complaint comes through GL debug output too
    try {
        Renderer r(scene, o);
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Usage);
        EXPECT_NE(std::string(e.what()).find("surfaceShading"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace cubetrace
