// Renderer::traceHostFrame: reflections traced from a G-buffer the host drew (its depth,
// normals and mirror mask, its camera matrices) are those of cubetrace's own frame.
#include <gtest/gtest.h>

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

TEST_F(HostFrameGlTest, ReflectionsFromTheHostsGBufferAreCubetracesOwn) {
    const Scene scene = loadScene("torus");
    const int w = 64, h = 64;
    const RenderOptions options{.width = w, .height = h, .probeSize = 64};
    // cubetrace's own frame, and its G-buffer as a host would have drawn it: window depth (the
    // same camera, as matrices), normals with no mirror flag and some turned away from the eye,
    // and the mirror mesh's index + 1 where it is.
    FrameCapture own;
    Renderer a(scene, options);
    a.renderFrame(nullptr, &own);
    const std::vector<glm::vec4> ownColor = readFloat4(a.reflectionTexture(), w, h);
    const std::vector<glm::uvec4> ownInfo = readUint4(a.reflectionInfoTexture(), w, h);

    const Camera& cam = scene.camera;
    const CameraUniforms u = makeCameraUniforms(cam, scene.worldBounds(), w, h);
    HostFrame frame;
    frame.view = glm::lookAt(cam.position, cam.target, cam.up);
    frame.projection = u.clipFromWorld * glm::inverse(frame.view);
    std::vector<float> depth(std::size_t(w * h), 1.0f);
    std::vector<glm::vec4> normal(depth.size(), glm::vec4(0.0f));
    std::vector<std::uint32_t> mirror(depth.size(), 0u);
    std::size_t mirrors = 0;
    for (std::size_t i = 0; i < depth.size(); ++i) {
        if (own.position[i].w < 0.5f) continue;
        const glm::vec4 clip = u.clipFromWorld * glm::vec4(glm::vec3(own.position[i]), 1.0f);
        depth[i] = clip.z / clip.w * 0.5f + 0.5f;
        normal[i] = glm::vec4(glm::vec3(own.normal[i]) * (i % 3 == 0 ? -2.0f : 1.0f), 0.0f);  // either side, any length
        if (own.normal[i].w > 0.5f) {
            mirror[i] = own.ids[i].x;
            ++mirrors;
        }
    }
    ASSERT_GT(mirrors, 300u);
    const HostTextures host(w, h);
    glTextureSubImage2D(host.depth, 0, 0, 0, w, h, GL_RED, GL_FLOAT, depth.data());
    glTextureSubImage2D(host.normal, 0, 0, 0, w, h, GL_RGBA, GL_FLOAT, normal.data());
    glTextureSubImage2D(host.mirror, 0, 0, 0, w, h, GL_RED_INTEGER, GL_UNSIGNED_INT, mirror.data());
    frame.depthTexture = host.depth;
    frame.normalTexture = host.normal;
    frame.mirrorTexture = host.mirror;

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
