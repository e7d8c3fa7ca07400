// examples/embed: a host program with a renderer of its own — its own vertex buffers, shaders,
// G-buffer and lighting — that takes the reflections of its curved mirrors from cubetrace
// (docs/embedding.md, "The host's own G-buffer"). cubetrace gets its geometry from the host's
// own vertex and index buffers (meshFromHostBuffers). Per frame:
//   1. the host draws its scene into its G-buffer: its own shaded colour, world normals, a
//      mirror id per pixel (mesh index + 1) and depth;
//   2. cubetrace::Renderer::traceHostFrame traces the mirror pixels' reflections from that
//      G-buffer (probes baked from the same scene) into a texture;
//   3. the host composes: its colour where the surface is not a mirror, the mirror's
//      reflectance times cubetrace's reflection where it is.
// cubetrace saves and restores the GL state it touches, so the host's bindings survive step 2.
//
// Usage: embed [--scene NAME|FILE] [--size WxH] [--probe-size N] [--frames N] [--headless]
//              [--screenshot OUT.png] [--compare-to REFERENCE.png]
// Windowed (GLFW) until the window closes or N frames; --headless (or --screenshot) renders N
// frames (default 1) in an EGL context without a window. --compare-to reads an image of the
// same scene and view (`cubetrace render --scene NAME --size WxH --probe-size N`) and checks the
// mirror pixels against it (exit 1 when they differ; README of this folder).
#include <epoxy/gl.h>
// epoxy first: GLFW must not pull in a GL header of its own.
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <cubetrace/headless_context.h>
#include <cubetrace/host_geometry.h>
#include <cubetrace/image_io.h>
#include <cubetrace/renderer.h>
#include <cubetrace/scene.h>

namespace {

struct Args {
    std::string scene = "torus";
    int width = 640, height = 480, probeSize = 512, frames = 0;
    bool headless = false;
    std::string screenshot, compareTo;
};

[[noreturn]] void usage(const std::string& why) {
    std::fprintf(stderr,
                 "embed: %s\nusage: embed [--scene NAME|FILE] [--size WxH] [--probe-size N] [--frames N] [--headless] "
                 "[--screenshot OUT.png] [--compare-to REFERENCE.png]\n",
                 why.c_str());
    std::exit(2);
}

int positiveInt(const std::string& flag, const std::string& value) {
    char* end = nullptr;
    const long v = std::strtol(value.c_str(), &end, 10);
    if (end == value.c_str() || *end != '\0' || v < 1 || v > 16384) usage(flag + " takes a whole number from 1 to 16384, not '" + value + "'");
    return int(v);
}

Args parse(int argc, char** argv) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        const std::string flag = argv[i];
        if (flag == "--headless") {
            a.headless = true;
            continue;
        }
        if (i + 1 >= argc) usage(flag == "--help" || flag == "-h" ? "help" : "unknown flag or missing value: " + flag);
        const std::string value = argv[++i];
        if (flag == "--scene") {
            a.scene = value;
        } else if (flag == "--size") {
            const auto x = value.find('x');
            if (x == std::string::npos) usage("--size takes WxH, not '" + value + "'");
            a.width = positiveInt(flag, value.substr(0, x));
            a.height = positiveInt(flag, value.substr(x + 1));
        } else if (flag == "--probe-size") {
            a.probeSize = positiveInt(flag, value);
        } else if (flag == "--frames") {
            a.frames = positiveInt(flag, value);
        } else if (flag == "--screenshot") {
            a.screenshot = value;
        } else if (flag == "--compare-to") {
            a.compareTo = value;
        } else {
            usage("unknown flag: " + flag);
        }
    }
    a.headless = a.headless || !a.screenshot.empty() || !a.compareTo.empty();
    if (a.headless && a.frames == 0) a.frames = 1;
    return a;
}

GLuint compile(GLenum stage, const char* source) {
    const GLuint shader = glCreateShader(stage);
    glShaderSource(shader, 1, &source, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[2048];
        glGetShaderInfoLog(shader, sizeof log, nullptr, log);
        throw std::runtime_error(std::string("shader: ") + log);
    }
    return shader;
}

GLuint program(const char* vertex, const char* fragment) {
    const GLuint p = glCreateProgram(), vs = compile(GL_VERTEX_SHADER, vertex), fs = compile(GL_FRAGMENT_SHADER, fragment);
    glAttachShader(p, vs);
    glAttachShader(p, fs);
    glLinkProgram(p);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) throw std::runtime_error("program link failed");
    return p;
}

// The host's forward pass: Lambert under the scene's light, written sRGB-encoded; besides it
// the world normal, the mirror id and depth: the G-buffer cubetrace reads.
constexpr const char* kSceneVertex = R"(#version 450 core
layout(location = 0) in vec3 aPosition;  // world space (the host transforms its meshes once)
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec2 aUv;
uniform mat4 uClipFromWorld;
out vec3 vPosition;
out vec3 vNormal;
out vec2 vUv;
void main() {
    vPosition = aPosition;
    vNormal = aNormal;
    vUv = aUv;
    gl_Position = uClipFromWorld * vec4(aPosition, 1.0);
})";
constexpr const char* kSceneFragment = R"(#version 450 core
in vec3 vPosition;
in vec3 vNormal;
in vec2 vUv;
layout(binding = 0) uniform sampler2D uBaseColor;  // sRGB texture, decoded on fetch; white without one
uniform vec3 uEye, uAlbedo, uLightDirection, uLightColor, uAmbient;
uniform uint uMirrorId;  // mesh index + 1 on mirrors, else 0
layout(location = 0) out vec4 outColor;
layout(location = 1) out vec4 outNormal;
layout(location = 2) out uint outMirror;
vec3 toSrgb(vec3 c) { return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, greaterThan(c, vec3(0.0031308))); }
void main() {
    vec3 n = normalize(vNormal);
    if (dot(n, uEye - vPosition) < 0.0) n = -n;  // two-sided
    vec3 c = uAlbedo * texture(uBaseColor, vUv).rgb * (uAmbient + uLightColor * max(0.0, dot(n, -uLightDirection)));
    outColor = vec4(toSrgb(clamp(c, 0.0, 1.0)), 1.0);
    outNormal = vec4(n, 0.0);
    outMirror = uMirrorId;
})";
// The host's look, given to cubetrace too (RenderOptions::surfaceShading), so that what the
// mirrors reflect is shaded as the host shades: the same Lambert as kSceneFragment's, written
// against the lighting block cubetrace fills from the scene (common/shading.glsl). Here it is
// cubetrace's own formula as well, which keeps this program comparable pixel for pixel with
// `cubetrace render`; a host with another look changes both.
constexpr const char* kHostShading = R"(
vec3 surfaceShading(vec3 albedo, vec3 n, vec3 position, uint material) {
    return albedo * (lighting.ambientColor.rgb + lighting.lightColor.rgb * max(0.0, dot(n, -lighting.lightDirection.xyz)));
})";

// Composition: the mirror's reflectance times cubetrace's reflected radiance on mirror pixels.
constexpr const char* kFullscreenVertex = R"(#version 450 core
void main() {
    vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
})";
constexpr const char* kComposeFragment = R"(#version 450 core
layout(binding = 0) uniform sampler2D uColor;
layout(binding = 1) uniform usampler2D uMirror;
layout(binding = 2) uniform sampler2D uReflection;  // cubetrace's: linear, reflectance not applied
layout(std430, binding = 0) readonly buffer Reflectance { vec4 reflectance[]; };  // per mirror id - 1
layout(location = 0) out vec4 outColor;
vec3 toSrgb(vec3 c) { return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, greaterThan(c, vec3(0.0031308))); }
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    uint id = texelFetch(uMirror, p, 0).x;
    if (id == 0u) {
        outColor = texelFetch(uColor, p, 0);
        return;
    }
    vec3 c = reflectance[id - 1u].rgb * texelFetch(uReflection, p, 0).rgb;
    outColor = vec4(toSrgb(clamp(c, 0.0, 1.0)), 1.0);
})";

struct GpuMesh {
    GLuint vertexArray = 0, buffer = 0, indices = 0;
    GLsizei count = 0;
    std::size_t vertexCount = 0;
    glm::vec3 albedo{1.0f};
    GLuint texture = 0;  // the host's texture of the mesh's material
    GLuint mirrorId = 0;
};

GLuint texture2D(GLenum format, int w, int h) {
    GLuint t = 0;
    glCreateTextures(GL_TEXTURE_2D, 1, &t);
    glTextureStorage2D(t, 1, format, w, h);
    glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    return t;
}

// The host's renderer: everything here is the host's, cubetrace only traces.
class HostRenderer {
public:
    HostRenderer(const cubetrace::Scene& scene, int width, int height) : scene_(scene), width_(width), height_(height) {
        sceneProgram_ = program(kSceneVertex, kSceneFragment);
        composeProgram_ = program(kFullscreenVertex, kComposeFragment);
        // Textures: sRGB-encoded 8-bit, mipmapped; row 0 is the image's top, at v = 0.
        const std::uint8_t white[4] = {255, 255, 255, 255};
        textures_.push_back(texture2D(GL_SRGB8_ALPHA8, 1, 1));
        glTextureSubImage2D(textures_[0], 0, 0, 0, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, white);
        for (const cubetrace::Texture& t : scene.textures) {
            GLuint id = 0;
            glCreateTextures(GL_TEXTURE_2D, 1, &id);
            const int levels = 1 + int(std::floor(std::log2(float(std::max(t.width, t.height)))));
            glTextureStorage2D(id, levels, GL_SRGB8_ALPHA8, t.width, t.height);
            glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
            glTextureSubImage2D(id, 0, 0, 0, t.width, t.height, GL_RGBA, GL_UNSIGNED_BYTE, t.rgba.data());
            glGenerateTextureMipmap(id);
            glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
            glTextureParameteri(id, GL_TEXTURE_WRAP_S, GL_REPEAT);
            glTextureParameteri(id, GL_TEXTURE_WRAP_T, GL_REPEAT);
            textures_.push_back(id);
        }
        std::vector<glm::vec4> reflectance(scene.meshes.size(), glm::vec4(0.0f));
        for (std::size_t i = 0; i < scene.meshes.size(); ++i) {
            const cubetrace::Mesh& mesh = scene.meshes[i];
            const cubetrace::Material& material = scene.materials.at(std::size_t(mesh.material));
            GpuMesh g;
            g.albedo = glm::vec3(material.baseColor);
            g.mirrorId = material.mirror ? GLuint(i + 1) : 0u;
            g.texture = textures_.at(std::size_t(material.texture + 1));
            reflectance[i] = glm::vec4(material.reflectance, 1.0f);
            const std::vector<glm::vec3> positions = cubetrace::worldPositions(mesh);
            const glm::mat3 normalMatrix = glm::transpose(glm::inverse(glm::mat3(mesh.worldFromObject)));
            std::vector<float> vertices;
            vertices.reserve(positions.size() * 8);
            for (std::size_t v = 0; v < positions.size(); ++v) {
                const glm::vec3 n = glm::normalize(normalMatrix * mesh.normals[v]);
                const glm::vec2 uv = v < mesh.uvs.size() ? mesh.uvs[v] : glm::vec2(0.0f);
                vertices.insert(vertices.end(), {positions[v].x, positions[v].y, positions[v].z, n.x, n.y, n.z, uv.x, uv.y});
            }
            glCreateBuffers(1, &g.buffer);
            glNamedBufferStorage(g.buffer, GLsizeiptr(vertices.size() * sizeof(float)), vertices.data(), 0);
            glCreateBuffers(1, &g.indices);
            glNamedBufferStorage(g.indices, GLsizeiptr(mesh.indices.size() * sizeof(std::uint32_t)), mesh.indices.data(), 0);
            glCreateVertexArrays(1, &g.vertexArray);
            glVertexArrayVertexBuffer(g.vertexArray, 0, g.buffer, 0, 8 * sizeof(float));
            glVertexArrayElementBuffer(g.vertexArray, g.indices);
            for (GLuint a = 0; a < 3; ++a) {
                glEnableVertexArrayAttrib(g.vertexArray, a);
                glVertexArrayAttribFormat(g.vertexArray, a, a == 2 ? 2 : 3, GL_FLOAT, GL_FALSE, a * 3 * sizeof(float));
                glVertexArrayAttribBinding(g.vertexArray, a, 0);
            }
            g.count = GLsizei(mesh.indices.size());
            g.vertexCount = positions.size();
            meshes_.push_back(g);
        }
        glCreateBuffers(1, &reflectance_);
        glNamedBufferStorage(reflectance_, GLsizeiptr(reflectance.size() * sizeof(glm::vec4)), reflectance.data(), 0);
        color_ = texture2D(GL_RGBA8, width, height);
        normal_ = texture2D(GL_RGBA32F, width, height);
        mirror_ = texture2D(GL_R32UI, width, height);
        depth_ = texture2D(GL_DEPTH_COMPONENT32F, width, height);
        glCreateFramebuffers(1, &gbuffer_);
        glNamedFramebufferTexture(gbuffer_, GL_COLOR_ATTACHMENT0, color_, 0);
        glNamedFramebufferTexture(gbuffer_, GL_COLOR_ATTACHMENT1, normal_, 0);
        glNamedFramebufferTexture(gbuffer_, GL_COLOR_ATTACHMENT2, mirror_, 0);
        glNamedFramebufferTexture(gbuffer_, GL_DEPTH_ATTACHMENT, depth_, 0);
        const GLenum draw[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
        glNamedFramebufferDrawBuffers(gbuffer_, 3, draw);
        if (glCheckNamedFramebufferStatus(gbuffer_, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) throw std::runtime_error("G-buffer incomplete");
        glCreateVertexArrays(1, &empty_);

        // The camera as cubetrace's own renders set it up (src/passes/gpu_scene.cpp), so that
        // `cubetrace render` of the same scene sees through the same pixels.
        const cubetrace::Camera& camera = scene.camera;
        const cubetrace::Bounds bounds = scene.worldBounds();
        const float diag = glm::length(bounds.max - bounds.min);
        const float far = glm::length(camera.position - 0.5f * (bounds.min + bounds.max)) + diag;
        view_ = glm::lookAt(camera.position, camera.target, camera.up);
        projection_ = glm::perspective(glm::radians(camera.fovYDegrees), float(width) / float(height), far * 1e-4f, far);
    }

    ~HostRenderer() {
        for (GpuMesh& g : meshes_) {
            glDeleteVertexArrays(1, &g.vertexArray);
            glDeleteBuffers(1, &g.buffer);
            glDeleteBuffers(1, &g.indices);
        }
        const GLuint textures[4] = {color_, normal_, mirror_, depth_};
        glDeleteTextures(4, textures);
        glDeleteTextures(GLsizei(textures_.size()), textures_.data());
        glDeleteFramebuffers(1, &gbuffer_);
        glDeleteVertexArrays(1, &empty_);
        glDeleteBuffers(1, &reflectance_);
        glDeleteProgram(sceneProgram_);
        glDeleteProgram(composeProgram_);
    }

    // 1. The host's own pass.
    void drawGBuffer() {
        glBindFramebuffer(GL_FRAMEBUFFER, gbuffer_);
        glViewport(0, 0, width_, height_);
        glEnable(GL_DEPTH_TEST);
        glDisable(GL_CULL_FACE);
        const float sky[4] = {0.55f, 0.7f, 0.9f, 1.0f}, zero[4] = {0, 0, 0, 0};
        const GLuint none[4] = {0, 0, 0, 0};
        glClearNamedFramebufferfv(gbuffer_, GL_COLOR, 0, sky);
        glClearNamedFramebufferfv(gbuffer_, GL_COLOR, 1, zero);
        glClearNamedFramebufferuiv(gbuffer_, GL_COLOR, 2, none);
        glClearNamedFramebufferfi(gbuffer_, GL_DEPTH_STENCIL, 0, 1.0f, 0);
        glUseProgram(sceneProgram_);
        const glm::mat4 clipFromWorld = projection_ * view_;
        glUniformMatrix4fv(glGetUniformLocation(sceneProgram_, "uClipFromWorld"), 1, GL_FALSE, glm::value_ptr(clipFromWorld));
        glUniform3fv(glGetUniformLocation(sceneProgram_, "uEye"), 1, glm::value_ptr(scene_.camera.position));
        glUniform3fv(glGetUniformLocation(sceneProgram_, "uLightDirection"), 1, glm::value_ptr(scene_.light.direction));
        glUniform3fv(glGetUniformLocation(sceneProgram_, "uLightColor"), 1, glm::value_ptr(scene_.light.color));
        glUniform3fv(glGetUniformLocation(sceneProgram_, "uAmbient"), 1, glm::value_ptr(scene_.ambient));
        const GLint albedo = glGetUniformLocation(sceneProgram_, "uAlbedo"), mirror = glGetUniformLocation(sceneProgram_, "uMirrorId");
        for (const GpuMesh& g : meshes_) {
            glUniform3fv(albedo, 1, glm::value_ptr(g.albedo));
            glUniform1ui(mirror, g.mirrorId);
            glBindTextureUnit(0, g.texture);
            glBindVertexArray(g.vertexArray);
            glDrawElements(GL_TRIANGLES, g.count, GL_UNSIGNED_INT, nullptr);
        }
    }

    // What cubetrace traces: the host's own vertex and index buffers (read back once), with the
    // scene's materials, textures and light, so that its probes see what the host draws.
    cubetrace::Scene reflectionScene() const {
        cubetrace::Scene s;
        s.name = scene_.name;
        s.materials = scene_.materials;
        s.textures = scene_.textures;
        s.light = scene_.light;
        s.ambient = scene_.ambient;
        s.camera = scene_.camera;
        for (std::size_t i = 0; i < meshes_.size(); ++i) {
            const GpuMesh& g = meshes_[i];
            const cubetrace::HostMeshBuffers layout{.vertexBuffer = g.buffer, .vertexCount = g.vertexCount, .stride = 8 * sizeof(float),
                                                    .positionOffset = 0, .normalOffset = 3 * sizeof(float), .uvOffset = 6 * sizeof(float),
                                                    .indexBuffer = g.indices, .indexCount = std::size_t(g.count)};
            s.meshes.push_back(cubetrace::meshFromHostBuffers(layout, scene_.meshes[i].name, scene_.meshes[i].material));
        }
        return s;
    }

    // 2. cubetrace's part: the host's depth, normals and mirror ids in, reflections out.
    cubetrace::HostFrame frame() const {
        return {.depthTexture = depth_, .normalTexture = normal_, .mirrorTexture = mirror_, .view = view_, .projection = projection_};
    }

    // 3. The host composes into `target` (0: the window).
    void compose(GLuint target, GLuint reflection) {
        glBindFramebuffer(GL_FRAMEBUFFER, target);
        glViewport(0, 0, width_, height_);
        glDisable(GL_DEPTH_TEST);
        glUseProgram(composeProgram_);
        glBindTextureUnit(0, color_);
        glBindTextureUnit(1, mirror_);
        glBindTextureUnit(2, reflection);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, reflectance_);
        glBindVertexArray(empty_);
        glDrawArrays(GL_TRIANGLES, 0, 3);
    }

    // The mirror id of each pixel, row 0 at the top (as cubetrace::Image).
    std::vector<GLuint> mirrorIds() const {
        std::vector<GLuint> ids(std::size_t(width_) * std::size_t(height_));
        glGetTextureImage(mirror_, 0, GL_RED_INTEGER, GL_UNSIGNED_INT, GLsizei(ids.size() * sizeof(GLuint)), ids.data());
        std::vector<GLuint> flipped(ids.size());
        for (int y = 0; y < height_; ++y)
            std::copy_n(ids.begin() + std::ptrdiff_t(y) * width_, width_, flipped.begin() + std::ptrdiff_t(height_ - 1 - y) * width_);
        return flipped;
    }

private:
    const cubetrace::Scene& scene_;
    int width_, height_;
    std::vector<GpuMesh> meshes_;
    std::vector<GLuint> textures_;  // [0]: white
    GLuint sceneProgram_ = 0, composeProgram_ = 0, reflectance_ = 0, empty_ = 0;
    GLuint color_ = 0, normal_ = 0, mirror_ = 0, depth_ = 0, gbuffer_ = 0;
    glm::mat4 view_{1.0f}, projection_{1.0f};
};

// Reads back framebuffer `fb` (RGBA8), row 0 at the top.
cubetrace::Image readBack(GLuint fb, int w, int h) {
    cubetrace::Image image;
    image.width = w;
    image.height = h;
    image.rgba.resize(std::size_t(w) * std::size_t(h) * 4);
    std::vector<std::uint8_t> rows(image.rgba.size());
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fb);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rows.data());
    const std::size_t row = std::size_t(w) * 4;
    for (int y = 0; y < h; ++y) std::copy_n(rows.begin() + std::ptrdiff_t(y * row), row, image.rgba.begin() + std::ptrdiff_t((h - 1 - y) * row));
    return image;
}

// The mirror pixels of `image` against `reference`: the share whose colour is within 2/255 in
// every channel. The host reconstructs positions from its depth buffer while `cubetrace render`
// keeps them in a float G-buffer, so a ray that grazes an edge can meet another surface; those
// few pixels differ by much, every other one by rounding.
int compareMirrors(const cubetrace::Image& image, const cubetrace::Image& reference, const std::vector<GLuint>& ids) {
    if (reference.width != image.width || reference.height != image.height) {
        std::fprintf(stderr, "embed: the reference is %dx%d, the frame %dx%d\n", reference.width, reference.height, image.width, image.height);
        return 1;
    }
    std::size_t mirrors = 0, close = 0;
    int worst = 0;
    for (std::size_t i = 0; i < ids.size(); ++i) {
        if (ids[i] == 0) continue;
        ++mirrors;
        int d = 0;
        for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(image.rgba[4 * i + c]) - int(reference.rgba[4 * i + c])));
        close += d <= 2;
        worst = std::max(worst, d);
    }
    const double share = mirrors ? double(close) / double(mirrors) : 0.0;
    std::printf("embed: %zu mirror pixels, %.2f %% within 2/255 of the reference (largest difference %d/255)\n", mirrors, 100.0 * share, worst);
    return mirrors > 0 && share >= 0.99 ? 0 : 1;
}

int run(const Args& args) {
    std::unique_ptr<cubetrace::HeadlessContext> headless;
    GLFWwindow* window = nullptr;
    if (args.headless) {
        headless = std::make_unique<cubetrace::HeadlessContext>();
    } else {
        if (!glfwInit()) throw std::runtime_error("GLFW could not initialize (no display? try --headless)");
        glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
        glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
        glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
        glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
        window = glfwCreateWindow(args.width, args.height, "cubetrace embed", nullptr, nullptr);
        if (!window) throw std::runtime_error("no OpenGL 4.5 window (try --headless)");
        glfwMakeContextCurrent(window);
    }
    int status = 0;
    {  // every GL object of the host and of cubetrace goes before the context does
        const cubetrace::Scene scene = cubetrace::loadScene(args.scene);
        HostRenderer host(scene, args.width, args.height);
        const cubetrace::Scene traced = host.reflectionScene();  // the renderer keeps a reference
        cubetrace::RenderOptions options{.width = args.width, .height = args.height, .probeSize = args.probeSize};
        options.surfaceShading = kHostShading;
        cubetrace::Renderer reflections(traced, options);

        GLuint output = 0, outputColor = 0;  // headless: the host composes into a framebuffer of its own
        if (headless) {
            outputColor = texture2D(GL_RGBA8, args.width, args.height);
            glCreateFramebuffers(1, &output);
            glNamedFramebufferTexture(output, GL_COLOR_ATTACHMENT0, outputColor, 0);
        }
        for (int frame = 0; args.frames == 0 || frame < args.frames; ++frame) {
            if (window && glfwWindowShouldClose(window)) break;
            host.drawGBuffer();
            reflections.traceHostFrame(host.frame());
            host.compose(output, reflections.reflectionTexture());
            if (window) {
                glfwSwapBuffers(window);
                glfwPollEvents();
                if (glfwGetKey(window, GLFW_KEY_ESCAPE) == GLFW_PRESS) glfwSetWindowShouldClose(window, GLFW_TRUE);
            }
        }
        if (!args.screenshot.empty() || !args.compareTo.empty()) {
            const cubetrace::Image image = readBack(output, args.width, args.height);
            if (!args.screenshot.empty()) {
                cubetrace::writePng(args.screenshot, image);
                std::printf("embed: wrote %s\n", args.screenshot.c_str());
            }
            if (!args.compareTo.empty()) status = compareMirrors(image, cubetrace::readImage(args.compareTo), host.mirrorIds());
        }
        if (output) {
            glDeleteFramebuffers(1, &output);
            glDeleteTextures(1, &outputColor);
        }
    }
    if (window) {
        glfwDestroyWindow(window);
        glfwTerminate();
    }
    return status;
}

}  // namespace

int main(int argc, char** argv) {
    const Args args = parse(argc, argv);
    try {
        return run(args);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "embed: %s\n", e.what());
        return 1;
    }
}
