// The scene model: what every pass, method and the reference read. Loaders (glTF, OBJ) and
// the built-in procedural scenes produce it; nothing in it knows about OpenGL.
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

namespace cubetrace {

/// An 8-bit RGBA image in sRGB encoding (as stored in PNG/JPEG files), row 0 = top row.
struct Texture {
    std::string name;
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgba;  ///< width * height * 4 bytes
};

struct Material {
    std::string name;
    glm::vec4 baseColor{1.0f};  ///< linear RGB + alpha, multiplied with the texture
    int texture = -1;           ///< index into Scene::textures, or -1
    bool mirror = false;        ///< a perfect mirror: shows reflectance * reflected radiance
    glm::vec3 reflectance{0.9f};  ///< linear RGB reflectance of a mirror
};

/// A triangle mesh in its object space, placed in the world by worldFromObject.
struct Mesh {
    std::string name;  ///< a mesh of several glTF primitives or OBJ materials: "name#primitive" / "name#material"
    std::string node;  ///< the glTF node that places it (instances of one mesh differ here); may be empty
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;  ///< one per position, unit length
    std::vector<glm::vec2> uvs;      ///< one per position (texture v = 0 is the image's top row)
    std::vector<std::uint32_t> indices;  ///< three per triangle, counter-clockwise = front
    int material = 0;                    ///< index into Scene::materials
    glm::mat4 worldFromObject{1.0f};

    std::size_t triangleCount() const { return indices.size() / 3; }
};

/// Direction the light travels (from the light into the scene), and its linear RGB radiance.
struct DirectionalLight {
    glm::vec3 direction = glm::normalize(glm::vec3(-0.3f, -1.0f, -0.5f));
    glm::vec3 color{1.0f};
};

/// A point or spot light of a scene file (glTF KHR_lights_punctual). cubetrace shades with the
/// DirectionalLight alone; these are the lamps `cubetrace glare` counts where a mirror shows
/// them (docs/glare.md).
struct PunctualLight {
    std::string name;
    glm::vec3 position{0.0f};
    glm::vec3 direction{0.0f, 0.0f, -1.0f};  ///< a spot light's axis, unit (its node's -Z)
    glm::vec3 color{1.0f};                   ///< linear RGB
    float intensity = 1.0f;                  ///< luminous intensity on the axis, cd (times color)
    float range = 0.0f;                      ///< beyond it the light is cut off; 0 = no limit
    bool spot = false;
    float innerConeRadians = 0.0f, outerConeRadians = 0.7853982f;  ///< spot: full intensity within inner, none past outer
};

struct Camera {
    glm::vec3 position{0.0f, 0.0f, 5.0f};
    glm::vec3 target{0.0f};
    glm::vec3 up{0.0f, 1.0f, 0.0f};
    float fovYDegrees = 45.0f;
    /// The up direction the image is made with: `up`, or where it runs parallel to the view
    /// (a plan view looking straight down) world +Y, else -Z (north at the top of the plan).
    glm::vec3 imageUp() const;
};

/// Axis-aligned bounding box in world space.
struct Bounds {
    glm::vec3 min{std::numeric_limits<float>::infinity()};
    glm::vec3 max{-std::numeric_limits<float>::infinity()};
    void extend(const glm::vec3& p) {
        min = glm::min(min, p);
        max = glm::max(max, p);
    }
    void extend(const Bounds& b) {
        min = glm::min(min, b.min);
        max = glm::max(max, b.max);
    }
    bool empty() const { return min.x > max.x; }
    bool contains(const glm::vec3& p) const { return glm::all(glm::greaterThanEqual(p, min)) && glm::all(glm::lessThanEqual(p, max)); }
    glm::vec3 center() const { return 0.5f * (min + max); }
    glm::vec3 extent() const { return max - min; }
};

struct Scene {
    std::string name;
    std::vector<Mesh> meshes;
    std::vector<Material> materials;
    std::vector<Texture> textures;
    DirectionalLight light;
    glm::vec3 ambient{0.15f};  ///< linear RGB ambient radiance
    std::vector<PunctualLight> lamps;  ///< point and spot lights of the file (not used for shading)
    Camera camera;
    /// Probe positions given by the scene (glTF empty nodes named probe*; the built-in scenes give
    /// none and leave their probes to the automatic placement).
    std::vector<glm::vec3> probes;

    bool isMirror(const Mesh& mesh) const { return materials.at(mesh.material).mirror; }
    std::size_t triangleCount() const;
    std::size_t mirrorCount() const;
    Bounds worldBounds() const;
    Bounds worldBounds(const Mesh& mesh) const;
};

/// World-space positions of a mesh (worldFromObject applied).
std::vector<glm::vec3> worldPositions(const Mesh& mesh);

/// Checks the invariants every pass relies on: finite vertex data, one normal and uv per
/// position, indices in range, material and texture indices in range, a sane camera.
/// Throws Error(Input) naming the scene, the mesh and the problem.
void validateScene(const Scene& scene);

/// Generalized winding number of a closed mesh around a point: about 1 inside, 0 outside.
/// Used to decide whether a mirror's closed surface contains a probe centre.
float windingNumber(const Mesh& mesh, const glm::vec3& worldPoint);

// ---- loading --------------------------------------------------------------------------

struct LoadOptions {
    /// Names of meshes or materials to turn into mirrors (the CLI's --mirror NAME).
    std::vector<std::string> mirrorNames;
};

/// glTF 2.0 (.gltf / .glb): node hierarchy flattened to world space, first camera, first
/// KHR_lights_punctual directional light (its point and spot lights in Scene::lamps), embedded
/// and external textures. A material is a
/// mirror when metallicFactor >= 0.99 and roughnessFactor <= 0.01, or extras {"mirror": true}.
Scene loadGltf(const std::filesystem::path& path);

/// Wavefront OBJ + MTL: a material is a mirror when its name starts with "mirror" or illum == 3.
Scene loadObj(const std::filesystem::path& path);

/// A built-in scene by name, or a file (.gltf, .glb, .obj) by path; applies options and
/// validates. Throws Error(Usage) for an unknown name, Error(Input) for a bad file.
Scene loadScene(std::string_view nameOrPath, const LoadOptions& options = {});

/// Marks meshes or materials with one of the given names as mirrors: a mesh by its name, by the
/// part before '#' (all parts of a glTF mesh or OBJ object) or by its node; a material by its
/// name. Throws Error(Usage) for a name that matches nothing, listing the names there are.
void applyMirrorNames(Scene& scene, const std::vector<std::string>& names);

// ---- built-in procedural scenes -----------------------------------------------------------

struct BuiltinSceneInfo {
    std::string_view name;
    std::string_view description;
};

/// The built-in scenes, in the order `cubetrace scenes` lists them.
const std::vector<BuiltinSceneInfo>& builtinScenes();

/// Builds a built-in scene; std::nullopt for an unknown name.
std::optional<Scene> makeBuiltinScene(std::string_view name);

/// A texture used in place of one that could not be read: a magenta/black checkerboard.
Texture fallbackTexture(std::string name);

}  // namespace cubetrace
