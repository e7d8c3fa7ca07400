// Scene-wide helpers: bounds, validation, winding numbers, and loading by name or path.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include <cubetrace/error.h>
#include <cubetrace/scene.h>

#include "util/finite.h"

namespace cubetrace {

namespace {

std::string lower(std::string_view s) {
    std::string out(s);
    std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return std::tolower(c); });
    return out;
}

}  // namespace

std::size_t Scene::triangleCount() const {
    std::size_t n = 0;
    for (const Mesh& m : meshes) n += m.triangleCount();
    return n;
}

std::size_t Scene::mirrorCount() const {
    return static_cast<std::size_t>(std::count_if(meshes.begin(), meshes.end(), [&](const Mesh& m) { return isMirror(m); }));
}

std::vector<glm::vec3> worldPositions(const Mesh& mesh) {
    std::vector<glm::vec3> out;
    out.reserve(mesh.positions.size());
    for (const glm::vec3& p : mesh.positions) out.push_back(glm::vec3(mesh.worldFromObject * glm::vec4(p, 1.0f)));
    return out;
}

Bounds Scene::worldBounds(const Mesh& mesh) const {
    Bounds b;
    for (const glm::vec3& p : mesh.positions) b.extend(glm::vec3(mesh.worldFromObject * glm::vec4(p, 1.0f)));
    return b;
}

Bounds Scene::worldBounds() const {
    Bounds b;
    for (const Mesh& m : meshes) b.extend(worldBounds(m));
    return b;
}

void validateScene(const Scene& scene) {
    const std::string where = "scene '" + scene.name + "'";
    CT_CHECK_AS(ErrorKind::Input, !scene.meshes.empty()) << where << ": has no triangle meshes";
    CT_CHECK_AS(ErrorKind::Input, !scene.materials.empty()) << where << ": has no materials";
    for (const Texture& t : scene.textures) {
        CT_CHECK_AS(ErrorKind::Input, t.width > 0 && t.height > 0 &&
                                          t.rgba.size() == std::size_t(t.width) * std::size_t(t.height) * 4)
            << where << ": texture '" << t.name << "' has inconsistent size " << t.width << "x" << t.height;
    }
    for (const Material& m : scene.materials) {
        CT_CHECK_AS(ErrorKind::Input, m.texture >= -1 && m.texture < int(scene.textures.size()))
            << where << ": material '" << m.name << "' refers to texture " << m.texture << " of "
            << scene.textures.size();
        CT_CHECK_AS(ErrorKind::Input, std::isfinite(m.baseColor.x) && std::isfinite(m.baseColor.y) &&
                                          std::isfinite(m.baseColor.z) && finite(m.reflectance))
            << where << ": material '" << m.name << "' has non-finite colours";
    }
    for (const Mesh& mesh : scene.meshes) {
        const std::string m = where + ", mesh '" + mesh.name + "'";
        const std::size_t n = mesh.positions.size();
        CT_CHECK_AS(ErrorKind::Input, n > 0 && !mesh.indices.empty()) << m << ": is empty";
        CT_CHECK_AS(ErrorKind::Input, mesh.normals.size() == n && mesh.uvs.size() == n)
            << m << ": has " << n << " positions but " << mesh.normals.size() << " normals and "
            << mesh.uvs.size() << " uvs";
        CT_CHECK_AS(ErrorKind::Input, mesh.indices.size() % 3 == 0)
            << m << ": index count " << mesh.indices.size() << " is not a multiple of 3";
        CT_CHECK_AS(ErrorKind::Input, mesh.material >= 0 && mesh.material < int(scene.materials.size()))
            << m << ": material index " << mesh.material << " out of range";
        CT_CHECK_AS(ErrorKind::Input, finite(mesh.worldFromObject)) << m << ": non-finite transform";
        for (std::size_t i = 0; i < n; ++i) {
            CT_CHECK_AS(ErrorKind::Input, finite(mesh.positions[i]) && finite(mesh.normals[i]) && finite(mesh.uvs[i]))
                << m << ": non-finite vertex data at vertex " << i;
        }
        for (std::size_t i = 0; i < mesh.indices.size(); ++i) {
            CT_CHECK_AS(ErrorKind::Input, mesh.indices[i] < n)
                << m << ": index " << mesh.indices[i] << " at " << i << " exceeds the vertex count " << n;
        }
    }
    for (const PunctualLight& l : scene.lamps) {
        CT_CHECK_AS(ErrorKind::Input, finite(l.position) && finite(l.direction) && finite(l.color) && std::isfinite(l.intensity) &&
                                          std::isfinite(l.range) && std::isfinite(l.innerConeRadians) &&
                                          std::isfinite(l.outerConeRadians))
            << where << ": light '" << l.name << "' has non-finite values";
    }
    const Camera& c = scene.camera;
    CT_CHECK_AS(ErrorKind::Input, finite(c.position) && finite(c.target) && finite(c.up))
        << where << ": non-finite camera";
    CT_CHECK_AS(ErrorKind::Input, glm::length(c.target - c.position) > 0.0f)
        << where << ": camera position equals its target";
    CT_CHECK_AS(ErrorKind::Input, c.fovYDegrees > 0.0f && c.fovYDegrees < 180.0f)
        << where << ": camera field of view " << c.fovYDegrees << " is not in (0, 180) degrees";
    CT_CHECK_AS(ErrorKind::Input, finite(scene.light.direction) && glm::length(scene.light.direction) > 0.0f)
        << where << ": light direction is zero or non-finite";
    for (const glm::vec3& p : scene.probes) CT_CHECK_AS(ErrorKind::Input, finite(p)) << where << ": non-finite probe";
}

glm::vec3 Camera::imageUp() const {
    const glm::vec3 forward = glm::normalize(target - position);
    if (glm::length(glm::cross(forward, glm::normalize(up))) > 1e-4f) return up;
    return std::abs(forward.y) < 0.5f ? glm::vec3(0.0f, 1.0f, 0.0f) : glm::vec3(0.0f, 0.0f, -1.0f);
}

float windingNumber(const Mesh& mesh, const glm::vec3& worldPoint) {
    // Sum of the signed solid angles of all triangles seen from the point (Van Oosterom &
    // Strackee 1983), divided by 4 pi: 1 inside a closed, outward-oriented surface, 0 outside,
    // and a fraction for open surfaces, so a threshold of 0.5 decides robustly.
    const std::vector<glm::vec3> world = worldPositions(mesh);
    double total = 0.0;
    for (std::size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
        const glm::dvec3 a = glm::dvec3(world[mesh.indices[i]]) - glm::dvec3(worldPoint);
        const glm::dvec3 b = glm::dvec3(world[mesh.indices[i + 1]]) - glm::dvec3(worldPoint);
        const glm::dvec3 c = glm::dvec3(world[mesh.indices[i + 2]]) - glm::dvec3(worldPoint);
        const double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
        const double num = glm::dot(a, glm::cross(b, c));
        const double den = la * lb * lc + glm::dot(a, b) * lc + glm::dot(b, c) * la + glm::dot(c, a) * lb;
        total += 2.0 * std::atan2(num, den);
    }
    // A transform that mirrors the mesh (negative determinant) turns its winding; its front
    // faces are then the clockwise ones (as glTF defines it), and outward stays outward.
    const double front = glm::determinant(glm::mat3(mesh.worldFromObject)) < 0.0f ? -1.0 : 1.0;
    return float(front * total / (4.0 * std::numbers::pi));
}

void applyMirrorNames(Scene& scene, const std::vector<std::string>& names) {
    for (const std::string& name : names) {
        bool found = false;
        for (Mesh& mesh : scene.meshes) {
            // Its own name, the name its parts share ("wheel" for "wheel#0", "wheel#1"), or its node's.
            const std::string_view base = std::string_view(mesh.name).substr(0, mesh.name.find('#'));
            if (mesh.name != name && base != name && (mesh.node.empty() || mesh.node != name)) continue;
            // Give the mesh a mirror material of its own so other meshes sharing the material stay as they are.
            Material m = scene.materials.at(mesh.material);
            m.name = name + " (mirror)";
            m.mirror = true;
            scene.materials.push_back(m);
            mesh.material = int(scene.materials.size()) - 1;
            found = true;
        }
        for (Material& material : scene.materials) {
            if (material.name != name) continue;
            material.mirror = true;
            found = true;
        }
        if (!found) {
            std::ostringstream known;
            for (const Mesh& mesh : scene.meshes) known << " " << mesh.name << (mesh.node.empty() || mesh.node == mesh.name ? "" : " (node " + mesh.node + ")");
            known << " | materials:";
            for (const Material& material : scene.materials) known << " " << material.name;
            throw Error(ErrorKind::Usage, "--mirror " + name + ": no mesh or material of that name in scene '" +
                                              scene.name + "' (meshes:" + known.str() + ")");
        }
    }
}

Scene loadScene(std::string_view nameOrPath, const LoadOptions& options) {
    Scene scene;
    if (std::optional<Scene> builtin = makeBuiltinScene(nameOrPath)) {
        scene = std::move(*builtin);
    } else {
        const std::filesystem::path path(nameOrPath);
        const std::string ext = lower(path.extension().string());
        if (ext == ".gltf" || ext == ".glb") {
            scene = loadGltf(path);
        } else if (ext == ".obj") {
            scene = loadObj(path);
        } else {
            std::string names;
            for (const BuiltinSceneInfo& info : builtinScenes()) names += std::string(names.empty() ? "" : ", ") + std::string(info.name);
            throw Error(ErrorKind::Usage, "scene '" + std::string(nameOrPath) + "': not a built-in scene (" + names +
                                              ") nor a .gltf/.glb/.obj file");
        }
    }
    applyMirrorNames(scene, options.mirrorNames);
    validateScene(scene);
    return scene;
}

}  // namespace cubetrace
