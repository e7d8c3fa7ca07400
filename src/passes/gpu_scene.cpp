#include "passes/gpu_scene.h"

#include <bit>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include <cubetrace/error.h>

#include "passes/bindings.h"

namespace cubetrace {

namespace {

struct GpuMaterial {  // std430 layout of shaders/common/scene.glsl Material
    glm::vec4 baseColor;
    glm::vec4 reflectance;
    glm::ivec4 info;
};

struct GpuLighting {  // std140 layout of shaders/common/scene.glsl Lighting
    glm::vec4 lightDirection, lightColor, ambientColor, skyZenith, skyHorizon, skyGround;
};

Bounds boundsOf(const std::vector<WorldVertex>& vertices) {
    Bounds b;
    for (const WorldVertex& v : vertices) b.extend(v.position);
    return b;
}

}  // namespace

std::vector<WorldVertex> worldVertices(const Mesh& mesh) {
    const glm::mat3 normalFromObject = glm::transpose(glm::inverse(glm::mat3(mesh.worldFromObject)));
    std::vector<WorldVertex> out(mesh.positions.size());
    for (std::size_t i = 0; i < out.size(); ++i) {
        out[i].position = glm::vec3(mesh.worldFromObject * glm::vec4(mesh.positions[i], 1.0f));
        out[i].normal = glm::normalize(normalFromObject * mesh.normals[i]);
        out[i].uv = mesh.uvs[i];
    }
    return out;
}

CameraUniforms makeCameraUniforms(const Camera& camera, const Bounds& bounds, int width, int height) {
    // Far plane just past the farthest scene point; near plane a fixed fraction of it, which
    // keeps a 32-bit float depth buffer precise (ratio 1e4).
    const float diag = bounds.empty() ? 1.0f : glm::length(bounds.extent());
    const float far = glm::length(camera.position - (bounds.empty() ? camera.target : bounds.center())) + diag;
    const float near = far * 1e-4f;
    CameraUniforms u;
    // glm::lookAt needs an up vector that is not parallel to the view direction: a camera looking
    // straight down (a plan view, --camera-pos 0,5,0 --camera-target 0,0,0) got a NaN matrix and
    // an empty image. Then world -Z is up in the image instead, north at the top of the plan.
    const glm::mat4 viewFromWorld = glm::lookAt(camera.position, camera.target, camera.imageUp());
    const glm::mat4 clipFromView =
        glm::perspective(glm::radians(camera.fovYDegrees), float(width) / float(height), near, far);
    u.clipFromWorld = clipFromView * viewFromWorld;
    u.worldFromClip = glm::inverse(u.clipFromWorld);
    u.eye = glm::vec4(camera.position, 1.0f);
    u.viewport = glm::vec4(float(width), float(height), 0.0f, 0.0f);
    return u;
}

bool GpuScene::updateMesh(std::size_t index) {
    CT_CHECK(index < ranges_.size()) << "mesh " << index << " of " << ranges_.size();
    const Mesh& mesh = scene_.meshes[index];
    Range& r = ranges_[index];
    if (mesh.positions.size() != r.vertexCount || mesh.indices.size() != std::size_t(r.count) || mesh.material != r.material ||
        scene_.isMirror(mesh) != r.mirror)
        return false;
    const std::vector<WorldVertex> world = worldVertices(mesh);
    r.bounds = boundsOf(world);
    vertices_.upload(world.data(), world.size() * sizeof(WorldVertex), std::size_t(r.baseVertex) * sizeof(WorldVertex));
    return true;
}

void GpuScene::uploadMaterials() {
    std::vector<GpuMaterial> materials;
    materialKeys_.clear();
    for (const Material& m : scene_.materials) {
        materials.push_back({m.baseColor, glm::vec4(m.reflectance, m.mirror ? 1.0f : 0.0f), glm::ivec4(m.texture >= 0, 0, 0, 0)});
        materialKeys_.push_back({m.texture, m.mirror});
    }
    materials_ = gl::Buffer("materials", materials.size() * sizeof(GpuMaterial), materials.data(), 0);
}

bool GpuScene::updateMaterials() {
    if (scene_.materials.size() != materialKeys_.size()) return false;
    for (std::size_t i = 0; i < materialKeys_.size(); ++i)
        if (!(MaterialKey{scene_.materials[i].texture, scene_.materials[i].mirror} == materialKeys_[i])) return false;
    uploadMaterials();
    return true;
}

GpuScene::GpuScene(const Scene& scene) : scene_(scene), vao_("scene vertices") {
    std::vector<WorldVertex> vertices;
    std::vector<std::uint32_t> indices;
    for (const Mesh& mesh : scene.meshes) {
        const std::vector<WorldVertex> world = worldVertices(mesh);
        ranges_.push_back({GLint(vertices.size()), GLuint(indices.size()), GLsizei(mesh.indices.size()), mesh.positions.size(),
                           boundsOf(world), mesh.material, scene.isMirror(mesh)});
        vertices.insert(vertices.end(), world.begin(), world.end());
        indices.insert(indices.end(), mesh.indices.begin(), mesh.indices.end());
    }
    // Dynamic storage: a moved mesh's vertices are rewritten in place (updateMesh).
    vertices_ = gl::Buffer("scene vertices", vertices.size() * sizeof(WorldVertex), vertices.data(), GL_DYNAMIC_STORAGE_BIT);
    indices_ = gl::Buffer("scene indices", indices.size() * sizeof(std::uint32_t), indices.data(), 0);
    glVertexArrayVertexBuffer(vao_.id(), 0, vertices_.id(), 0, sizeof(WorldVertex));
    glVertexArrayElementBuffer(vao_.id(), indices_.id());
    const GLuint offsets[3] = {offsetof(WorldVertex, position), offsetof(WorldVertex, normal), offsetof(WorldVertex, uv)};
    const GLint sizes[3] = {3, 3, 2};
    for (GLuint a = 0; a < 3; ++a) {
        glEnableVertexArrayAttrib(vao_.id(), a);
        glVertexArrayAttribFormat(vao_.id(), a, sizes[a], GL_FLOAT, GL_FALSE, offsets[a]);
        glVertexArrayAttribBinding(vao_.id(), a, 0);
    }

    uploadMaterials();

    const SkyColors sky;
    const GpuLighting lighting{glm::vec4(glm::normalize(scene.light.direction), 0.0f), glm::vec4(scene.light.color, 0.0f),
                               glm::vec4(scene.ambient, 0.0f), glm::vec4(sky.zenith, 0.0f),
                               glm::vec4(sky.horizon, 0.0f), glm::vec4(sky.ground, 0.0f)};
    lighting_ = gl::Buffer("lighting", sizeof lighting, &lighting, 0);
    camera_ = gl::Buffer("camera", sizeof(CameraUniforms), nullptr, GL_DYNAMIC_STORAGE_BIT);

    // Textures are sRGB-encoded 8-bit images: the GPU decodes to linear on fetch, before filtering.
    for (const Texture& t : scene.textures) {
        gl::Texture tex("texture:" + t.name, {.format = GL_SRGB8_ALPHA8, .width = t.width, .height = t.height,
                                              .levels = gl::mipLevels(t.width, t.height)});
        // Scene rows run top to bottom and uv v = 0 is the top row: upload row 0 at t = 0 so that
        // sampling at (u, v) reads the image's row v * height counted from the top.
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        glTextureSubImage2D(tex.id(), 0, 0, 0, t.width, t.height, GL_RGBA, GL_UNSIGNED_BYTE, t.rgba.data());
        glGenerateTextureMipmap(tex.id());
        textures_.push_back(std::move(tex));
    }
    white_ = gl::Texture("texture:white", {.format = GL_SRGB8_ALPHA8});
    const std::uint8_t white[4] = {255, 255, 255, 255};
    glTextureSubImage2D(white_.id(), 0, 0, 0, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, white);

    sampler_ = gl::Sampler("sampler:base colour");
    glSamplerParameteri(sampler_.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glSamplerParameteri(sampler_.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glSamplerParameteri(sampler_.id(), GL_TEXTURE_WRAP_S, GL_REPEAT);
    glSamplerParameteri(sampler_.id(), GL_TEXTURE_WRAP_T, GL_REPEAT);
}

void GpuScene::bind() const {
    glBindVertexArray(vao_.id());
    glBindBufferBase(GL_UNIFORM_BUFFER, binding::kUboLighting, lighting_.id());
    glBindBufferBase(GL_UNIFORM_BUFFER, binding::kUboCamera, camera_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, binding::kSsboMaterials, materials_.id());
}

void GpuScene::uploadCamera(const CameraUniforms& camera) {
    cameraUniforms_ = camera;
    camera_.upload(&camera, sizeof camera);
}

void GpuScene::draw(GLuint program, const std::function<bool(std::size_t)>& include, int instances) const {
    const std::uint32_t all = (1u << instances) - 1u;
    drawFaces(program, [&](std::size_t i) { return include(i) ? all : 0u; });
}

void GpuScene::drawFaces(GLuint program, const std::function<std::uint32_t(std::size_t)>& faces) const {
    bind();
    glBindSampler(binding::kTexBaseColor, sampler_.id());
    const GLint materialLoc = glGetUniformLocation(program, "uMaterial");
    const GLint meshLoc = glGetUniformLocation(program, "uMesh");
    const GLint maskLoc = glGetUniformLocation(program, "uFaceMask");
    for (std::size_t i = 0; i < scene_.meshes.size(); ++i) {
        const std::uint32_t mask = faces(i);
        if (mask == 0) continue;
        const int instances = std::popcount(mask);
        const Mesh& mesh = scene_.meshes[i];
        const Material& material = scene_.materials[std::size_t(mesh.material)];
        glBindTextureUnit(binding::kTexBaseColor,
                          material.texture >= 0 ? textures_[std::size_t(material.texture)].id() : white_.id());
        if (materialLoc >= 0) glProgramUniform1ui(program, materialLoc, GLuint(mesh.material));
        if (meshLoc >= 0) glProgramUniform1ui(program, meshLoc, GLuint(i));
        if (maskLoc >= 0) glProgramUniform1ui(program, maskLoc, GLuint(mask));
        const Range& r = ranges_[i];
        glDrawElementsInstancedBaseVertex(GL_TRIANGLES, r.count, GL_UNSIGNED_INT,
                                          reinterpret_cast<const void*>(std::uintptr_t(r.firstIndex) * sizeof(std::uint32_t)),
                                          instances, r.baseVertex);
    }
    glBindSampler(binding::kTexBaseColor, 0);
}

}  // namespace cubetrace
