// G-buffer against closed forms: over the sphere of sphere-room, the stored position and normal
// match a ray–sphere intersection of the camera ray through each pixel centre.
#include <gtest/gtest.h>

#include <cmath>

#include <glm/gtc/constants.hpp>

#include <cubetrace/scene.h>

#include "passes/gbuffer.h"
#include "passes/gpu_scene.h"
#include "scene/builtin_scenes.h"
#include "testsupport/gl_fixture.h"

namespace cubetrace {
namespace {

class GBufferGlTest : public test::GlTest {};

TEST_F(GBufferGlTest, SpherePixelsMatchRaySphereIntersection) {
    const Scene scene = loadScene("sphere-room");
    const int w = 96, h = 80;
    GpuScene gpu(scene);
    const CameraUniforms cam = makeCameraUniforms(scene.camera, scene.worldBounds(), w, h);
    gpu.uploadCamera(cam);
    GBufferPass pass{gl::ShaderSources()};
    GBuffer g = pass.makeTarget(w, h);
    pass.run(gpu, g);
    const GBufferData d = GBufferPass::read(g);

    std::size_t sphereMesh = 0;
    while (scene.meshes[sphereMesh].name != builtin::kSphereRoomMirrorName) ++sphereMesh;
    const glm::vec3 c = builtin::kSphereRoomSphereCenter;
    const float r = builtin::kSphereRoomSphereRadius;

    // A flat triangle of the uv sphere whose cells span delta = pi / 64 in both angles lies inside
    // the true sphere by at most r (1 - cos(delta / sqrt 2)) (at its circumcentre, 6e-4 r).
    const float delta = glm::pi<float>() / float(builtin::kSphereRoomSphereRings);
    const float gap = r * (1.0f - std::cos(delta / std::sqrt(2.0f)));
    int checked = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const std::size_t i = std::size_t(y * w + x);
            if (d.ids[i].x != sphereMesh + 1) continue;
            EXPECT_GT(d.normal[i].w, 0.5f) << "sphere pixel not flagged as mirror";
            const glm::vec2 ndc((x + 0.5f) / w * 2.0f - 1.0f, (y + 0.5f) / h * 2.0f - 1.0f);
            const glm::vec4 far = cam.worldFromClip * glm::vec4(ndc, 1.0f, 1.0f);
            const glm::vec3 o = scene.camera.position, dir = glm::normalize(glm::vec3(far) / far.w - o);
            const float b = glm::dot(o - c, dir), disc = b * b - (glm::dot(o - c, o - c) - r * r);
            if (disc <= 0.0f) continue;  // a silhouette pixel the tessellation covers but the sphere misses
            const float tNear = -b - std::sqrt(disc), tFar = -b + std::sqrt(disc);
            const glm::vec3 p(d.position[i]);
            const float t = glm::dot(p - o, dir);
            // Rasterizers snap vertices to a subpixel grid (GL_SUBPIXEL_BITS >= 4), so the stored
            // point may sit up to 1/16 pixel's footprint off the exact pixel-centre ray (llvmpipe:
            // about 1/120 pixel seen).
            const float snap = 2.0f * t * std::tan(glm::radians(scene.camera.fovYDegrees) * 0.5f) / float(h) / 16.0f;
            // On the camera ray through the pixel centre...
            EXPECT_LT(glm::length(glm::cross(p - o, dir)), snap) << x << "," << y;
            // ...on the near side of the sphere...
            EXPECT_LT(t, 0.5f * (tNear + tFar)) << x << "," << y;
            // ...and in the shell between the true sphere and the tessellation: together, the
            // ray–sphere intersection up to the tessellation's own error.
            EXPECT_LE(glm::length(p - c), r + snap) << x << "," << y;
            EXPECT_GE(glm::length(p - c), r - gap - snap) << x << "," << y;
            // Interpolated normals and the radial direction at the same point both lie in the
            // cone of the triangle's vertex normals (half-angle delta / sqrt 2).
            EXPECT_GT(glm::dot(glm::vec3(d.normal[i]), glm::normalize(p - c)), std::cos(delta * std::sqrt(2.0f)))
                << x << "," << y;
            ++checked;
        }
    EXPECT_GT(checked, w * h / 10) << "the default camera should see the sphere large";
}

}  // namespace
}  // namespace cubetrace
