// cubetrace inside a host's frame: the host's GL state is the same after cubetrace's calls as
// before, and the host's state does not change cubetrace's picture (gl/state.h).
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include <cubetrace/renderer.h>

#include "gl/gl.h"
#include "gl/state.h"
#include "testsupport/gl_fixture.h"

namespace cubetrace {
namespace {

class GlStateGlTest : public test::GlTest {};

/// What a host may have set, as (name, value) pairs, queried independently of StateGuard.
std::vector<std::pair<std::string, long long>> snapshot() {
    std::vector<std::pair<std::string, long long>> out;
    const auto integer = [&](const char* name, GLenum e) {
        GLint v[4] = {};
        glGetIntegerv(e, v);
        out.push_back({name, v[0]});
    };
    const auto integers4 = [&](const char* name, GLenum e) {
        GLint v[4] = {};
        glGetIntegerv(e, v);
        for (int i = 0; i < 4; ++i) out.push_back({std::string(name) + "[" + std::to_string(i) + "]", v[i]});
    };
    for (const auto& [name, cap] : std::vector<std::pair<const char*, GLenum>>{
             {"DEPTH_TEST", GL_DEPTH_TEST}, {"CULL_FACE", GL_CULL_FACE}, {"BLEND", GL_BLEND}, {"SCISSOR_TEST", GL_SCISSOR_TEST},
             {"STENCIL_TEST", GL_STENCIL_TEST}, {"SEAMLESS", GL_TEXTURE_CUBE_MAP_SEAMLESS}, {"CLIP_DISTANCE0", GL_CLIP_DISTANCE0},
             {"RASTERIZER_DISCARD", GL_RASTERIZER_DISCARD}, {"FRAMEBUFFER_SRGB", GL_FRAMEBUFFER_SRGB}})
        out.push_back({name, glIsEnabled(cap)});
    integer("DRAW_FRAMEBUFFER", GL_DRAW_FRAMEBUFFER_BINDING);
    integer("READ_FRAMEBUFFER", GL_READ_FRAMEBUFFER_BINDING);
    integer("PROGRAM", GL_CURRENT_PROGRAM);
    integer("VERTEX_ARRAY", GL_VERTEX_ARRAY_BINDING);
    integer("ACTIVE_TEXTURE", GL_ACTIVE_TEXTURE);
    integers4("VIEWPORT", GL_VIEWPORT);
    integers4("SCISSOR_BOX", GL_SCISSOR_BOX);
    integer("DEPTH_FUNC", GL_DEPTH_FUNC);
    integer("DEPTH_WRITEMASK", GL_DEPTH_WRITEMASK);
    integers4("COLOR_WRITEMASK", GL_COLOR_WRITEMASK);
    integer("CULL_FACE_MODE", GL_CULL_FACE_MODE);
    integer("STENCIL_FUNC", GL_STENCIL_FUNC);
    integer("STENCIL_REF", GL_STENCIL_REF);
    integer("STENCIL_VALUE_MASK", GL_STENCIL_VALUE_MASK);
    integer("STENCIL_WRITEMASK", GL_STENCIL_WRITEMASK);
    integer("STENCIL_PASS_DEPTH_PASS", GL_STENCIL_PASS_DEPTH_PASS);
    integer("STENCIL_BACK_FUNC", GL_STENCIL_BACK_FUNC);
    integer("STENCIL_BACK_FAIL", GL_STENCIL_BACK_FAIL);
    integer("FRONT_FACE", GL_FRONT_FACE);
    integer("CLIP_DEPTH_MODE", GL_CLIP_DEPTH_MODE);
    integer("PACK_ALIGNMENT", GL_PACK_ALIGNMENT);
    integer("UNPACK_ALIGNMENT", GL_UNPACK_ALIGNMENT);
    integer("PACK_ROW_LENGTH", GL_PACK_ROW_LENGTH);
    for (const auto& [name, e] : std::vector<std::pair<const char*, GLenum>>{
             {"PACK_SKIP_ROWS", GL_PACK_SKIP_ROWS}, {"PACK_SKIP_PIXELS", GL_PACK_SKIP_PIXELS}, {"PACK_IMAGE_HEIGHT", GL_PACK_IMAGE_HEIGHT},
             {"PACK_SWAP_BYTES", GL_PACK_SWAP_BYTES}, {"UNPACK_SKIP_ROWS", GL_UNPACK_SKIP_ROWS},
             {"UNPACK_SKIP_PIXELS", GL_UNPACK_SKIP_PIXELS}, {"UNPACK_SKIP_IMAGES", GL_UNPACK_SKIP_IMAGES},
             {"UNPACK_IMAGE_HEIGHT", GL_UNPACK_IMAGE_HEIGHT}, {"QUERY_BUFFER", GL_QUERY_BUFFER_BINDING}})
        integer(name, e);
    for (GLuint i = 0; i < 2; ++i) {
        const std::string at = "[" + std::to_string(i) + "]";
        out.push_back({"BLEND" + at, glIsEnabledi(GL_BLEND, i)});
        out.push_back({"SCISSOR_TEST" + at, glIsEnabledi(GL_SCISSOR_TEST, i)});
        GLboolean mask[4] = {};
        glGetBooleani_v(GL_COLOR_WRITEMASK, i, mask);
        for (int c = 0; c < 4; ++c) out.push_back({"COLOR_WRITEMASK" + at + std::to_string(c), mask[c]});
        GLint box[4] = {};
        glGetIntegeri_v(GL_VIEWPORT, i, box);
        for (int c = 0; c < 4; ++c) out.push_back({"VIEWPORT" + at + std::to_string(c), box[c]});
        glGetIntegeri_v(GL_SCISSOR_BOX, i, box);
        for (int c = 0; c < 4; ++c) out.push_back({"SCISSOR_BOX" + at + std::to_string(c), box[c]});
    }
    integer("PIXEL_PACK_BUFFER", GL_PIXEL_PACK_BUFFER_BINDING);
    integer("DISPATCH_INDIRECT_BUFFER", GL_DISPATCH_INDIRECT_BUFFER_BINDING);
    integer("SHADER_STORAGE_BUFFER", GL_SHADER_STORAGE_BUFFER_BINDING);
    integer("UNIFORM_BUFFER", GL_UNIFORM_BUFFER_BINDING);
    GLint active = 0;
    glGetIntegerv(GL_ACTIVE_TEXTURE, &active);
    for (int u = 0; u < gl::kGuardedTextureUnits; ++u) {
        glActiveTexture(GLenum(GL_TEXTURE0 + u));
        const std::string unit = "unit " + std::to_string(u) + " ";
        GLint v = 0;
        glGetIntegerv(GL_TEXTURE_BINDING_2D, &v);
        out.push_back({unit + "2D", v});
        glGetIntegerv(GL_TEXTURE_BINDING_CUBE_MAP_ARRAY, &v);
        out.push_back({unit + "CUBE_MAP_ARRAY", v});
        glGetIntegerv(GL_SAMPLER_BINDING, &v);
        out.push_back({unit + "sampler", v});
    }
    glActiveTexture(GLenum(active));
    for (int i = 0; i < gl::kGuardedImageUnits; ++i) {
        GLint v = 0;
        glGetIntegeri_v(GL_IMAGE_BINDING_NAME, GLuint(i), &v);
        out.push_back({"image " + std::to_string(i), v});
        glGetIntegeri_v(GL_IMAGE_BINDING_FORMAT, GLuint(i), &v);
        out.push_back({"image format " + std::to_string(i), v});
    }
    for (int i = 0; i < gl::kGuardedStorageBuffers; ++i) {
        GLint v = 0;
        GLint64 start = 0, size = 0;
        glGetIntegeri_v(GL_SHADER_STORAGE_BUFFER_BINDING, GLuint(i), &v);
        glGetInteger64i_v(GL_SHADER_STORAGE_BUFFER_START, GLuint(i), &start);
        glGetInteger64i_v(GL_SHADER_STORAGE_BUFFER_SIZE, GLuint(i), &size);
        out.push_back({"ssbo " + std::to_string(i), v});
        out.push_back({"ssbo start " + std::to_string(i), start});
        out.push_back({"ssbo size " + std::to_string(i), size});
    }
    for (int i = 0; i < gl::kGuardedUniformBuffers; ++i) {
        GLint v = 0;
        glGetIntegeri_v(GL_UNIFORM_BUFFER_BINDING, GLuint(i), &v);
        out.push_back({"ubo " + std::to_string(i), v});
    }
    return out;
}

/// A host's frame in the middle: its own framebuffer, program, vertex array, textures,
/// buffers, and enables that would spoil cubetrace's passes if they were left on.
struct HostState {
    GLuint texture = 0, framebuffer = 0, program = 0, vertexArray = 0, buffer = 0, sampler = 0;

    HostState() {
        glCreateTextures(GL_TEXTURE_2D, 1, &texture);
        glTextureStorage2D(texture, 1, GL_RGBA8, 32, 32);
        glCreateFramebuffers(1, &framebuffer);
        glNamedFramebufferTexture(framebuffer, GL_COLOR_ATTACHMENT0, texture, 0);
        glCreateVertexArrays(1, &vertexArray);
        glCreateBuffers(1, &buffer);
        glNamedBufferStorage(buffer, 4096, nullptr, GL_DYNAMIC_STORAGE_BIT);
        glCreateSamplers(1, &sampler);
        const char* source = "#version 450 core\nlayout(local_size_x = 1) in;\nvoid main() {}\n";
        const GLuint shader = glCreateShader(GL_COMPUTE_SHADER);
        glShaderSource(shader, 1, &source, nullptr);
        glCompileShader(shader);
        program = glCreateProgram();
        glAttachShader(program, shader);
        glLinkProgram(program);
        glDeleteShader(shader);

        glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
        glUseProgram(program);
        glBindVertexArray(vertexArray);
        glViewport(3, 5, 17, 19);
        glEnable(GL_SCISSOR_TEST);
        glScissor(1, 2, 3, 4);
        glEnable(GL_BLEND);
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_GREATER);
        glDepthMask(GL_FALSE);
        glColorMask(GL_TRUE, GL_FALSE, GL_TRUE, GL_FALSE);
        glEnable(GL_CULL_FACE);
        glCullFace(GL_FRONT);
        glFrontFace(GL_CW);
        glEnable(GL_STENCIL_TEST);
        glStencilFunc(GL_NOTEQUAL, 3, 0x0F);
        glStencilMask(0x0E);
        glStencilOp(GL_INCR, GL_DECR, GL_INVERT);
        glStencilFuncSeparate(GL_BACK, GL_LESS, 5, 0x33);
        glStencilOpSeparate(GL_BACK, GL_ZERO, GL_KEEP, GL_REPLACE);
        glEnable(GL_FRAMEBUFFER_SRGB);
        glDisable(GL_TEXTURE_CUBE_MAP_SEAMLESS);
        glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
        glPixelStorei(GL_PACK_ALIGNMENT, 8);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 2);
        glPixelStorei(GL_PACK_ROW_LENGTH, 3);
        // Skips that made the renderer's uploads read past their data (a crash in the driver)
        // and its read-backs fail.
        glPixelStorei(GL_UNPACK_SKIP_PIXELS, 3);
        glPixelStorei(GL_UNPACK_SKIP_ROWS, 2);
        glPixelStorei(GL_UNPACK_SKIP_IMAGES, 1);
        glPixelStorei(GL_UNPACK_IMAGE_HEIGHT, 7);
        glPixelStorei(GL_PACK_SKIP_ROWS, 1);
        glPixelStorei(GL_PACK_SKIP_PIXELS, 2);
        glPixelStorei(GL_PACK_IMAGE_HEIGHT, 5);
        glPixelStorei(GL_PACK_SWAP_BYTES, GL_TRUE);
        glBindBuffer(GL_QUERY_BUFFER, buffer);  // a query result would be written there
        // Indexed state: draw buffer 1 and viewport 1 differ from index 0.
        glEnablei(GL_BLEND, 1);
        glDisablei(GL_BLEND, 0);
        glColorMaski(1, GL_FALSE, GL_TRUE, GL_FALSE, GL_TRUE);
        glViewportIndexedf(1, 7, 9, 11, 13);
        glScissorIndexed(1, 2, 3, 5, 7);
        glDisablei(GL_SCISSOR_TEST, 1);
        glBindBuffer(GL_PIXEL_PACK_BUFFER, buffer);  // a read into client memory would go here
        glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, buffer);
        for (int u = 0; u < 9; ++u) {
            glBindTextureUnit(GLuint(u), texture);
            glBindSampler(GLuint(u), sampler);
        }
        glActiveTexture(GL_TEXTURE5);
        glBindImageTexture(0, texture, 0, GL_FALSE, 0, GL_READ_WRITE, GL_RGBA8);
        for (GLuint i = 0; i < 8; ++i) glBindBufferRange(GL_SHADER_STORAGE_BUFFER, i, buffer, GLintptr(256 * i), 256);
        glBindBufferBase(GL_UNIFORM_BUFFER, 0, buffer);
        glBindBufferBase(GL_UNIFORM_BUFFER, 1, buffer);
    }

    ~HostState() {
        // Back to GL's defaults for the tests that follow in this process.
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        glUseProgram(0);
        glBindVertexArray(0);
        glDisable(GL_SCISSOR_TEST);
        glDisable(GL_BLEND);
        glDisable(GL_DEPTH_TEST);
        glDepthFunc(GL_LESS);
        glDepthMask(GL_TRUE);
        glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
        glDisable(GL_CULL_FACE);
        glCullFace(GL_BACK);
        glFrontFace(GL_CCW);
        glDisable(GL_STENCIL_TEST);
        glStencilFunc(GL_ALWAYS, 0, ~0u);
        glStencilMask(~0u);
        glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
        glDisable(GL_FRAMEBUFFER_SRGB);
        glClipControl(GL_LOWER_LEFT, GL_NEGATIVE_ONE_TO_ONE);
        glPixelStorei(GL_PACK_ALIGNMENT, 4);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
        glPixelStorei(GL_PACK_ROW_LENGTH, 0);
        glPixelStorei(GL_UNPACK_SKIP_PIXELS, 0);
        glPixelStorei(GL_UNPACK_SKIP_ROWS, 0);
        glPixelStorei(GL_UNPACK_SKIP_IMAGES, 0);
        glPixelStorei(GL_UNPACK_IMAGE_HEIGHT, 0);
        glPixelStorei(GL_PACK_SKIP_ROWS, 0);
        glPixelStorei(GL_PACK_SKIP_PIXELS, 0);
        glPixelStorei(GL_PACK_IMAGE_HEIGHT, 0);
        glPixelStorei(GL_PACK_SWAP_BYTES, GL_FALSE);
        glBindBuffer(GL_QUERY_BUFFER, 0);
        glColorMaski(1, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
        glViewportIndexedf(1, 0, 0, 0, 0);
        glScissorIndexed(1, 0, 0, 0, 0);
        glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
        glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, 0);
        for (GLuint u = 0; u < 9; ++u) {
            glBindTextureUnit(u, 0);
            glBindSampler(u, 0);
        }
        glActiveTexture(GL_TEXTURE0);
        glBindImageTexture(0, 0, 0, GL_FALSE, 0, GL_READ_ONLY, GL_R8);
        for (GLuint i = 0; i < 8; ++i) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, i, 0);
        glBindBufferBase(GL_UNIFORM_BUFFER, 0, 0);
        glBindBufferBase(GL_UNIFORM_BUFFER, 1, 0);
        glDeleteProgram(program);
        glDeleteSamplers(1, &sampler);
        glDeleteBuffers(1, &buffer);
        glDeleteVertexArrays(1, &vertexArray);
        glDeleteFramebuffers(1, &framebuffer);
        glDeleteTextures(1, &texture);
    }
};

TEST_F(GlStateGlTest, AFrameLeavesTheHostsStateAsItFoundIt) {
    const Scene scene = loadScene("sphere-room");
    const RenderOptions options{.width = 48, .height = 48, .probeSize = 32};
    Image clean;
    {
        Renderer r(scene, options);
        clean = r.render();
    }
    const HostState host;
    const auto before = snapshot();
    Image inHost;
    {
        Renderer r(scene, options);  // construction (programs, probes, BVH) included
        r.renderFrame();
        inHost = r.readImage();
        r.resize(40, 40);
        r.setProbes({glm::vec3(0.0f, 1.0f, 0.0f)});
        EXPECT_EQ(snapshot(), before) << "after resize and setProbes";
    }
    const auto after = snapshot();
    ASSERT_EQ(after.size(), before.size());
    for (std::size_t i = 0; i < before.size(); ++i) EXPECT_EQ(after[i].second, before[i].second) << before[i].first;
    // And the host's blending, scissor, depth, culling, masks, clip control and pixel-store
    // settings did not reach cubetrace's passes: the same picture as in a clean context.
    EXPECT_TRUE(inHost.rgba == clean.rgba);
}

TEST_F(GlStateGlTest, NamesResizeDeletedAreNotBoundAgain) {
    // A host that left the renderer's reflection texture on a unit and its image framebuffer as
    // the read framebuffer: resize deletes both, and binding them again was an error.
    const Scene scene = loadScene("torus");
    Renderer r(scene, {.width = 32, .height = 32, .probeSize = 16});
    r.renderFrame();
    glBindTextureUnit(3, r.reflectionTexture());
    glBindFramebuffer(GL_READ_FRAMEBUFFER, r.imageFramebuffer());
    while (glGetError() != GL_NO_ERROR) {
    }
    r.resize(24, 24);
    EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
    // What is bound now is 0 or a live object (GL may give a new one the freed name).
    GLint texture = -1, framebuffer = -1;
    glActiveTexture(GL_TEXTURE3);
    glGetIntegerv(GL_TEXTURE_BINDING_2D, &texture);
    glActiveTexture(GL_TEXTURE0);
    glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &framebuffer);
    EXPECT_TRUE(texture == 0 || glIsTexture(GLuint(texture))) << texture;
    EXPECT_TRUE(framebuffer == 0 || glIsFramebuffer(GLuint(framebuffer))) << framebuffer;
    glBindTextureUnit(3, 0);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
}

TEST_F(GlStateGlTest, AProgramTheHostDeletedWhileCurrentIsNotRestored) {
    // GL keeps a program deleted while current in use until another one is; once a frame has
    // used its own, that program is gone, and binding it again would be an error. The host is
    // left with no program, what it would have had after any other draw.
    const Scene scene = loadScene("sphere-room");
    const GLuint program = glCreateProgram();
    const GLuint shader = glCreateShader(GL_VERTEX_SHADER);
    const char* source = "#version 450 core\nvoid main() { gl_Position = vec4(0.0); }\n";
    glShaderSource(shader, 1, &source, nullptr);
    glCompileShader(shader);
    glAttachShader(program, shader);
    glLinkProgram(program);
    glDeleteShader(shader);
    glUseProgram(program);
    glDeleteProgram(program);  // flagged: still current
    {
        Renderer r(scene, {.width = 32, .height = 32, .probeSize = 16});
        r.renderFrame();
    }
    EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
    GLint current = -1;
    glGetIntegerv(GL_CURRENT_PROGRAM, &current);
    EXPECT_EQ(current, 0);
}

}  // namespace
}  // namespace cubetrace
