// Renderer::traceHostFrame: reflections traced from a G-buffer the host drew (its depth,
// normals and mirror mask, its camera matrices) are those of cubetrace's own frame.
#include <gtest/gtest.h>

#include <memory>
#include <utility>

#include <cmath>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include <cubetrace/error.h>
#include <cubetrace/renderer.h>

#include "gl/gl.h"
#include "passes/gpu_scene.h"
#include "reference/rays.h"
#include "testsupport/gl_fixture.h"

namespace cubetrace {
namespace {

class HostFrameGlTest : public test::GlTest {};

struct HostTextures {
    GLuint depth = 0, normal = 0, mirror = 0;
    HostTextures(int w, int h) {
        glCreateTextures(GL_TEXTURE_2D, 1, &depth);
        glTextureStorage2D(depth, 1, GL_R32F, w, h);
        glCreateTextures(GL_TEXTURE_2D, 1, &normal);
        glTextureStorage2D(normal, 1, GL_RGBA32F, w, h);
        glCreateTextures(GL_TEXTURE_2D, 1, &mirror);
        glTextureStorage2D(mirror, 1, GL_R32UI, w, h);
    }
    ~HostTextures() {
        const GLuint all[3] = {depth, normal, mirror};
        glDeleteTextures(3, all);
    }
};

std::vector<glm::vec4> readFloat4(GLuint texture, int w, int h) {
    std::vector<glm::vec4> out(std::size_t(w * h));
    glGetTextureImage(texture, 0, GL_RGBA, GL_FLOAT, GLsizei(out.size() * sizeof(glm::vec4)), out.data());
    return out;
}

std::vector<glm::uvec4> readUint4(GLuint texture, int w, int h) {
    std::vector<glm::uvec4> out(std::size_t(w * h));
    glGetTextureImage(texture, 0, GL_RGBA_INTEGER, GL_UNSIGNED_INT, GLsizei(out.size() * sizeof(glm::uvec4)), out.data());
    return out;
}

/// A G-buffer as a host would have drawn it, from a renderer's own frame `own` of `camera`:
/// window depth (the same camera, as matrices), normals with no mirror flag and some turned
/// away from the eye, and the mirror mesh's index + 1 where it is.
struct HostGBuffer {
    explicit HostGBuffer(int w, int h) : textures(w, h) {}
    HostTextures textures;
    HostFrame frame;
    std::vector<float> depth;
    std::vector<glm::vec4> normal;
    std::vector<std::uint32_t> mirror;
    std::size_t mirrors = 0;
};

std::unique_ptr<HostGBuffer> hostGBufferOf(const Scene& scene, const Camera& cam, const FrameCapture& own, int w, int h) {
    auto g = std::make_unique<HostGBuffer>(w, h);
    const CameraUniforms u = makeCameraUniforms(cam, scene.worldBounds(), w, h);
    g->frame.view = glm::lookAt(cam.position, cam.target, cam.up);
    g->frame.projection = u.clipFromWorld * glm::inverse(g->frame.view);
    g->depth.assign(std::size_t(w * h), 1.0f);
    g->normal.assign(g->depth.size(), glm::vec4(0.0f));
    g->mirror.assign(g->depth.size(), 0u);
    for (std::size_t i = 0; i < g->depth.size(); ++i) {
        if (own.position[i].w < 0.5f) continue;
        const glm::vec4 clip = u.clipFromWorld * glm::vec4(glm::vec3(own.position[i]), 1.0f);
        g->depth[i] = clip.z / clip.w * 0.5f + 0.5f;
        g->normal[i] = glm::vec4(glm::vec3(own.normal[i]) * (i % 3 == 0 ? -2.0f : 1.0f), 0.0f);  // either side, any length
        if (own.normal[i].w > 0.5f) {
            g->mirror[i] = own.ids[i].x;
            ++g->mirrors;
        }
    }
    glTextureSubImage2D(g->textures.depth, 0, 0, 0, w, h, GL_RED, GL_FLOAT, g->depth.data());
    glTextureSubImage2D(g->textures.normal, 0, 0, 0, w, h, GL_RGBA, GL_FLOAT, g->normal.data());
    glTextureSubImage2D(g->textures.mirror, 0, 0, 0, w, h, GL_RED_INTEGER, GL_UNSIGNED_INT, g->mirror.data());
    g->frame.depthTexture = g->textures.depth;
    g->frame.normalTexture = g->textures.normal;
    g->frame.mirrorTexture = g->textures.mirror;
    return g;
}

/// Mirror pixels whose reflection is within 1 % in every channel in both.
std::size_t sameReflections(const std::vector<std::uint32_t>& mirror, const std::vector<glm::vec4>& a, const std::vector<glm::vec4>& b) {
    std::size_t same = 0;
    for (std::size_t i = 0; i < mirror.size(); ++i) {
        const glm::vec3 d = glm::abs(glm::vec3(a[i]) - glm::vec3(b[i]));
        same += mirror[i] != 0 && std::max(d.x, std::max(d.y, d.z)) <= 0.01f;
    }
    return same;
}

TEST_F(HostFrameGlTest, ReflectionsFromTheHostsGBufferAreCubetracesOwn) {
    const Scene scene = loadScene("torus");
    const int w = 64, h = 64;
    const RenderOptions options{.width = w, .height = h, .probeSize = 64};
    // cubetrace's own frame, and its G-buffer as a host would have drawn it.
    FrameCapture own;
    Renderer a(scene, options);
    a.renderFrame(nullptr, &own);
    const std::vector<glm::vec4> ownColor = readFloat4(a.reflectionTexture(), w, h);
    const std::vector<glm::uvec4> ownInfo = readUint4(a.reflectionInfoTexture(), w, h);
    const std::unique_ptr<HostGBuffer> g = hostGBufferOf(scene, scene.camera, own, w, h);
    const HostFrame& frame = g->frame;
    const std::vector<float>& depth = g->depth;
    const std::vector<glm::vec4>& normal = g->normal;
    const std::vector<std::uint32_t>& mirror = g->mirror;
    const std::size_t mirrors = g->mirrors;
    ASSERT_GT(mirrors, 300u);

    Renderer b(scene, options);
    FrameStats stats;
    b.traceHostFrame(frame, &stats);
    EXPECT_EQ(stats.mirrorPixels, mirrors);
    const std::vector<glm::vec4> hostColor = readFloat4(b.reflectionTexture(), w, h);
    const std::vector<glm::uvec4> hostInfo = readUint4(b.reflectionInfoTexture(), w, h);

    // The same normals in view space, as many deferred renderers keep them: the same frame.
    std::vector<glm::vec4> viewNormal(normal.size());
    const glm::mat3 viewFromWorldNormals = glm::transpose(glm::inverse(glm::mat3(frame.view)));
    for (std::size_t i = 0; i < normal.size(); ++i) viewNormal[i] = glm::vec4(viewFromWorldNormals * glm::vec3(normal[i]), 0.0f);
    const HostTextures viewHost(w, h);
    glTextureSubImage2D(viewHost.depth, 0, 0, 0, w, h, GL_RED, GL_FLOAT, depth.data());
    glTextureSubImage2D(viewHost.normal, 0, 0, 0, w, h, GL_RGBA, GL_FLOAT, viewNormal.data());
    glTextureSubImage2D(viewHost.mirror, 0, 0, 0, w, h, GL_RED_INTEGER, GL_UNSIGNED_INT, mirror.data());
    HostFrame inView = frame;
    inView.normalTexture = viewHost.normal;
    inView.normalSpace = HostFrame::NormalSpace::View;
    b.traceHostFrame(inView);
    const std::vector<glm::vec4> viewColor = readFloat4(b.reflectionTexture(), w, h);
    std::size_t sameInView = 0;
    for (std::size_t i = 0; i < depth.size(); ++i) {
        const glm::vec3 d = glm::abs(glm::vec3(viewColor[i]) - glm::vec3(hostColor[i]));
        sameInView += mirror[i] != 0 && std::max(d.x, std::max(d.y, d.z)) <= 1e-3f;
    }
    // Rounding in the change of basis moves a grazing ray or two (measured: 1575 of 1576; 178
    // when the normals are taken for world-space ones).
    EXPECT_GE(double(sameInView), 0.998 * double(mirrors)) << sameInView << " of " << mirrors << " the same with view-space normals";
    // The positions come back from 32-bit depth, a little off the G-buffer's own: the same
    // outcome and a colour within 1 % on nearly every mirror pixel (measured: 1565 of 1576;
    // the rest land a texel apart in the torus' reflections of itself; 1549 before the import
    // moved each point off the surface by the depth's rounding, host_gbuffer.comp.glsl).
    std::size_t same = 0;
    for (std::size_t i = 0; i < depth.size(); ++i) {
        if (mirror[i] == 0) {
            EXPECT_EQ(hostInfo[i].y & 0xFu, 0u) << "not a mirror pixel, yet traced: " << i;
            continue;
        }
        const glm::vec3 d = glm::abs(glm::vec3(hostColor[i]) - glm::vec3(ownColor[i]));
        same += (hostInfo[i].y & 0xFu) == (ownInfo[i].y & 0xFu) && std::max(d.x, std::max(d.y, d.z)) <= 0.01f;
    }
    EXPECT_GE(double(same), 0.99 * double(mirrors)) << same << " of " << mirrors;
    // The torus's self-test is skipped by cells, which allow for the rasterizer's rounding of a
    // point, not for a position rebuilt from depth: the host frame runs every first segment's
    // self-test (methods/cubetrace.cpp), so its rays read more of the mirrors' BVH (measured:
    // 2536 bytes a ray against 1019; 1508 with the cells left on).
    double ownBytes = 0.0, hostBytes = 0.0;
    for (std::size_t i = 0; i < depth.size(); ++i) {
        if (mirror[i] == 0) continue;
        ownBytes += ownInfo[i].z;
        hostBytes += hostInfo[i].z;
    }
    EXPECT_GT(hostBytes, 2.0 * ownBytes) << hostBytes / double(mirrors) << " against " << ownBytes / double(mirrors) << " bytes a ray";
}

TEST_F(HostFrameGlTest, PlanarTracesTheHostsCameraNotTheScenes) {
    // planar draws the mirror image of the scene from the camera's mirror image: with a host's
    // frame that is the host's camera. It took the scene's, and most mirror pixels showed the
    // reflection seen from there.
    const Scene scene = loadScene("planar");
    Scene moved = scene;
    moved.camera.position += glm::vec3(0.8f, 0.3f, 0.0f);
    const int w = 64, h = 64;
    const RenderOptions options{.width = w, .height = h, .probeSize = 32, .method = "planar"};
    FrameCapture own;
    Renderer a(moved, options);
    a.renderFrame(nullptr, &own);
    const std::vector<glm::vec4> ownColor = readFloat4(a.reflectionTexture(), w, h);
    const std::unique_ptr<HostGBuffer> g = hostGBufferOf(moved, moved.camera, own, w, h);
    ASSERT_GT(g->mirrors, 300u);
    Renderer b(scene, options);  // the scene's own camera is elsewhere
    b.traceHostFrame(g->frame);
    const std::size_t same = sameReflections(g->mirror, readFloat4(b.reflectionTexture(), w, h), ownColor);
    EXPECT_GE(double(same), 0.99 * double(g->mirrors)) << same << " of " << g->mirrors;
}

TEST_F(HostFrameGlTest, AMissingOrMisfitTextureIsAUsageError) {
    const Scene scene = loadScene("torus");
    Renderer r(scene, {.width = 32, .height = 32, .probeSize = 32});
    const HostTextures wrongSize(16, 32);
    HostFrame frame{.depthTexture = wrongSize.depth, .normalTexture = wrongSize.normal, .mirrorTexture = 0};
    try {
        r.traceHostFrame(frame);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Usage);
        EXPECT_NE(std::string(e.what()).find("depthTexture is 16x32"), std::string::npos) << e.what();
    }
    const HostTextures fit(32, 32);
    frame = {.depthTexture = fit.depth, .normalTexture = fit.normal, .mirrorTexture = fit.mirror, .projection = glm::mat4(0.0f)};
    try {
        r.traceHostFrame(frame);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("finite and invertible"), std::string::npos) << e.what();
    }
    frame = {.depthTexture = fit.depth, .normalTexture = fit.normal, .mirrorTexture = 0};
    try {
        r.traceHostFrame(frame);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("mirrorTexture: not a texture"), std::string::npos) << e.what();
    }
    // A mirror mask in a normalized format (read through an unsigned-integer sampler: undefined)
    // and normals in an integer one.
    GLuint unorm = 0, integer = 0;
    glCreateTextures(GL_TEXTURE_2D, 1, &unorm);
    glTextureStorage2D(unorm, 1, GL_R8, 32, 32);
    glCreateTextures(GL_TEXTURE_2D, 1, &integer);
    glTextureStorage2D(integer, 1, GL_RGBA32I, 32, 32);
    for (const auto& [f, needle] : {std::pair{HostFrame{.depthTexture = fit.depth, .normalTexture = fit.normal, .mirrorTexture = unorm},
                                             "mirrorTexture: an unsigned-integer format"},
                                   std::pair{HostFrame{.depthTexture = fit.depth, .normalTexture = integer, .mirrorTexture = fit.mirror},
                                             "normalTexture: a float or normalized format"}}) {
        try {
            r.traceHostFrame(f);
            ADD_FAILURE() << "no error for " << needle;
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::Usage);
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    }
    glDeleteTextures(1, &unorm);
    glDeleteTextures(1, &integer);
}

}  // namespace
}  // namespace cubetrace
