// The scene on the GPU: one vertex/index buffer of world-space triangles (the very triangles
// the CPU reference loads), materials in a storage buffer, textures, lighting and camera
// uniform blocks. Every raster pass draws through it.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include <cubetrace/scene.h>

#include "gl/objects.h"

namespace cubetrace {

/// World-space vertex as uploaded: meshes are transformed on the CPU once, so passes need no
/// per-mesh matrices and the reference traces exactly the same triangles.
struct WorldVertex {
    glm::vec3 position;
    glm::vec3 normal;
    glm::vec2 uv;
};

/// World-space copy of one mesh (positions transformed, normals by the inverse transpose).
std::vector<WorldVertex> worldVertices(const Mesh& mesh);

/// Camera matrices, also the std140 layout of the CameraBlock uniform block.
struct CameraUniforms {
    glm::mat4 clipFromWorld{1.0f};
    glm::mat4 worldFromClip{1.0f};
    glm::vec4 eye{0.0f};
    glm::vec4 viewport{0.0f};
};

/// Perspective camera for an image size; near/far planes fitted to the scene bounds.
CameraUniforms makeCameraUniforms(const Camera& camera, const Bounds& sceneBounds, int width, int height);

/// Sky and lighting constants shared with the CPU reference.
struct SkyColors {
    glm::vec3 zenith{0.25f, 0.45f, 0.85f};
    glm::vec3 horizon{0.75f, 0.82f, 0.92f};
    glm::vec3 ground{0.2f, 0.18f, 0.16f};
};

class GpuScene {
public:
    explicit GpuScene(const Scene& scene);

    const Scene& scene() const { return scene_; }
    /// Binds the lighting UBO and material SSBO (bindings.h) and the vertex array.
    void bind() const;
    /// Draws every mesh for which `include(meshIndex)` is true, with uMaterial/uMesh set on the
    /// program and the base colour texture bound; `instances` > 1 for layered (cube) draws.
    void draw(GLuint program, const std::function<bool(std::size_t)>& include, int instances = 1) const;
    /// Layered cube draws: each mesh once per cube face in its bit mask `faces(meshIndex)` (bit f
    /// = face f; 0 skips the mesh), as popcount instances with the mask in uFaceMask, so the
    /// vertex shader maps instance i to the i-th face set.
    void drawFaces(GLuint program, const std::function<std::uint32_t(std::size_t)>& faces) const;
    void uploadCamera(const CameraUniforms& camera);
    /// The camera last uploaded: this frame's, the renderer's own or a host's (traceHostFrame).
    const CameraUniforms& cameraUniforms() const { return cameraUniforms_; }
    /// Rewrites one mesh's world-space vertices after its transform or positions changed. False
    /// (and nothing written) when its vertex or index count, its material or whether that is a
    /// mirror changed: build a new GpuScene then (the mirrors' BVH and bounds depend on it).
    bool updateMesh(std::size_t index);
    /// Rewrites the materials' values (base colour, reflectance) after they changed in place.
    /// False (and nothing written) when the material count, a material's texture or whether it
    /// is a mirror changed: build a new GpuScene then (textures, the mirrors' BVH).
    bool updateMaterials();
    /// How many meshes were uploaded.
    std::size_t meshCount() const { return ranges_.size(); }
    /// World bounds of a mesh as uploaded (kept with its vertices: no pass over them per use).
    const Bounds& meshBounds(std::size_t index) const { return ranges_.at(index).bounds; }
    /// The shared linear-mipmap-linear, repeat sampler of base colour textures.
    GLuint textureSampler() const { return sampler_.id(); }

private:
    struct Range {
        GLint baseVertex;
        GLuint firstIndex;
        GLsizei count;
        std::size_t vertexCount;
        Bounds bounds;
        int material;  ///< the mesh's material, and whether it was a mirror, when uploaded
        bool mirror;
    };
    void uploadMaterials();

    const Scene& scene_;
    gl::Buffer vertices_, indices_, materials_, lighting_, camera_;
    gl::VertexArray vao_;
    std::vector<Range> ranges_;
    CameraUniforms cameraUniforms_;
    struct MaterialKey {
        int texture;
        bool mirror;
        bool operator==(const MaterialKey&) const = default;
    };
    std::vector<MaterialKey> materialKeys_;  ///< per material when uploaded
    std::vector<gl::Texture> textures_;
    gl::Texture white_;
    gl::Sampler sampler_;
};

}  // namespace cubetrace
