// glTF 2.0 loader (.gltf and .glb) on tinygltf. tinygltf parses the JSON and the buffers but
// checks little of what they say (accessor ranges, index values, node graphs), so every
// number this file reads from the model is validated here before it is used to index memory.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <tiny_gltf.h>

#include <cubetrace/error.h>
#include <cubetrace/scene.h>

#include "scene/loader_util.h"
#include "util/finite.h"

namespace cubetrace {

namespace {

// Deeper hierarchies come from broken exporters or hostile files; 64 also bounds the recursion.
constexpr int kMaxNodeDepth = 64;

// Image callback for tinygltf: keeps the encoded bytes so that decodeTexture can check the size
// before decoding and a bad image becomes a fallback instead of a failed load (tinygltf's own
// loader fails the whole file). Images in a bufferView are skipped here: tinygltf hands them
// over as &buffer.data[byteOffset] with the view's length, unchecked, so they are read after
// parsing, once the view has been validated.
bool keepEncodedImage(tinygltf::Image* image, int /*imageIndex*/, std::string* /*err*/, std::string* /*warn*/,
                      int /*reqWidth*/, int /*reqHeight*/, const unsigned char* bytes, int size, void* /*user*/) {
    if (image->bufferView >= 0 || bytes == nullptr || size <= 0) return true;
    image->image.assign(bytes, bytes + size);
    image->as_is = true;  // tinygltf's flag for "image holds the file's bytes, not pixels"
    return true;
}

// File access for tinygltf's external buffers and images: regular files of bounded size only,
// so a uri naming /dev/zero, a FIFO or a huge file cannot hang the load or exhaust memory; and
// no path expansion (older tinygltf ran wordexp on uris, i.e. shell expansion).
bool fileExists(const std::string& file, void* /*user*/) {
    std::error_code ec;
    return std::filesystem::is_regular_file(file, ec);
}

std::string expandFilePath(const std::string& file, void* /*user*/) { return file; }

bool readWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& file, void* /*user*/) {
    std::string why;
    std::optional<std::vector<std::uint8_t>> bytes = loader::readRegularFile(file, why);
    if (!bytes) {
        if (err) *err += why + "\n";
        return false;
    }
    *out = std::move(*bytes);
    return true;
}

bool refuseWrite(std::string* err, const std::string& file, const std::vector<unsigned char>& /*bytes*/,
                 void* /*user*/) {
    if (err) *err += "cubetrace does not write " + file + "\n";
    return false;
}

int componentSize(int componentType) {
    switch (componentType) {
        case TINYGLTF_COMPONENT_TYPE_BYTE:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
        case TINYGLTF_COMPONENT_TYPE_SHORT:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
        case TINYGLTF_COMPONENT_TYPE_INT:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
        default: return 0;
    }
}

const char* componentName(int componentType) {
    switch (componentType) {
        case TINYGLTF_COMPONENT_TYPE_BYTE: return "BYTE";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return "UNSIGNED_BYTE";
        case TINYGLTF_COMPONENT_TYPE_SHORT: return "SHORT";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return "UNSIGNED_SHORT";
        case TINYGLTF_COMPONENT_TYPE_INT: return "INT";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return "UNSIGNED_INT";
        case TINYGLTF_COMPONENT_TYPE_FLOAT: return "FLOAT";
        default: return "unknown";
    }
}

int componentCount(int type) {
    switch (type) {
        case TINYGLTF_TYPE_SCALAR: return 1;
        case TINYGLTF_TYPE_VEC2: return 2;
        case TINYGLTF_TYPE_VEC3: return 3;
        case TINYGLTF_TYPE_VEC4: return 4;
        default: return 0;
    }
}

const char* typeName(int type) {
    switch (type) {
        case TINYGLTF_TYPE_SCALAR: return "SCALAR";
        case TINYGLTF_TYPE_VEC2: return "VEC2";
        case TINYGLTF_TYPE_VEC3: return "VEC3";
        case TINYGLTF_TYPE_VEC4: return "VEC4";
        default: return "a matrix or unknown type";
    }
}

/// A validated accessor: element i starts at data + i * stride and holds `components` values.
struct AccessorView {
    const std::uint8_t* data = nullptr;
    std::size_t count = 0;
    std::size_t stride = 0;
    int componentType = 0;
    bool normalized = false;

    const std::uint8_t* element(std::size_t i) const { return data + i * stride; }
};

float readFloat(const std::uint8_t* p) {
    float f;
    std::memcpy(&f, p, sizeof f);  // glTF data need not be aligned for the host
    return f;
}

/// One component as a float: FLOAT as is, normalised unsigned integers scaled to [0, 1].
float readComponent(const AccessorView& view, std::size_t i, int component) {
    const std::uint8_t* p = view.element(i) + std::size_t(component) * std::size_t(componentSize(view.componentType));
    switch (view.componentType) {
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return float(*p) / 255.0f;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            std::uint16_t v;
            std::memcpy(&v, p, sizeof v);
            return float(v) / 65535.0f;
        }
        default: return readFloat(p);
    }
}

std::uint32_t readIndex(const AccessorView& view, std::size_t i) {
    const std::uint8_t* p = view.element(i);
    switch (view.componentType) {
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return *p;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            std::uint16_t v;
            std::memcpy(&v, p, sizeof v);
            return v;
        }
        default: {
            std::uint32_t v;
            std::memcpy(&v, p, sizeof v);
            return v;
        }
    }
}

/// Whether a transform squashes space so far that its inverse transpose, which carries normals,
/// is useless: |det| below 1e-6 of the product of its axes' lengths. That ratio is 1 for every
/// rotation and scale, however uneven, and falls toward 0 only when an axis is scaled to zero or
/// a shear makes the axes nearly coincide.
bool flattens(const glm::mat4& worldFromObject) {
    const glm::dmat3 m{glm::mat3(worldFromObject)};  // double: a scale of 1e20 would overflow a float det
    const double axes = glm::length(m[0]) * glm::length(m[1]) * glm::length(m[2]);
    return !(std::abs(glm::determinant(m)) > 1e-6 * axes);
}

/// Whether the world-space positions and normals the renderer derives from a mesh (positions
/// by worldFromObject, normals by its inverse transpose, as src/passes/gpu_scene.cpp does) are
/// all finite in 32-bit floats.
bool worldDataFinite(const Mesh& mesh) {
    const glm::mat3 normalFromObject = glm::transpose(glm::inverse(glm::mat3(mesh.worldFromObject)));
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        const glm::vec3 p(mesh.worldFromObject * glm::vec4(mesh.positions[i], 1.0f));
        const glm::vec3 n = glm::normalize(normalFromObject * mesh.normals[i]);
        for (int c = 0; c < 3; ++c)
            if (!std::isfinite(p[c]) || !std::isfinite(n[c])) return false;
    }
    return true;
}

/// An empty node named probe* (any case: Blender names copies "Probe.001"): no mesh, camera,
/// light or children, so that a group node "probes" holding them is not one itself.
bool isProbeNode(const tinygltf::Node& node) {
    if (node.mesh >= 0 || node.camera >= 0 || !node.children.empty() || node.extensions.count("KHR_lights_punctual") != 0)
        return false;
    return loader::startsWithAnyCase(node.name, "probe");
}

/// Primitive modes that make triangles: TRIANGLES (also the default, -1), TRIANGLE_STRIP and
/// TRIANGLE_FAN.
bool isTriangleMode(int mode) {
    return mode == -1 || mode == TINYGLTF_MODE_TRIANGLES || mode == TINYGLTF_MODE_TRIANGLE_STRIP ||
           mode == TINYGLTF_MODE_TRIANGLE_FAN;
}
bool isTriangleList(int mode) { return mode == -1 || mode == TINYGLTF_MODE_TRIANGLES; }

/// A triangle mode's vertex sequence as a list of triangles, three indices each, with the
/// windings the glTF spec gives (3.7.2.1): strip triangle i is (v_i, v_i+1, v_i+2) for even i
/// and (v_i+1, v_i, v_i+2) for odd i; fan triangle i is (v_i+1, v_i+2, v_0). A strip or fan of
/// fewer than three vertices has none.
std::vector<std::uint32_t> triangleList(int mode, std::vector<std::uint32_t> sequence) {
    if (isTriangleList(mode)) return sequence;
    std::vector<std::uint32_t> out;
    if (sequence.size() < 3) return out;
    out.reserve(3 * (sequence.size() - 2));
    for (std::size_t i = 0; i + 2 < sequence.size(); ++i) {
        if (mode == TINYGLTF_MODE_TRIANGLE_FAN)
            out.insert(out.end(), {sequence[i + 1], sequence[i + 2], sequence[0]});
        else if (i % 2 == 0)
            out.insert(out.end(), {sequence[i], sequence[i + 1], sequence[i + 2]});
        else
            out.insert(out.end(), {sequence[i + 1], sequence[i], sequence[i + 2]});
    }
    return out;
}

template <typename T>
bool inRange(int index, const std::vector<T>& items) {
    return index >= 0 && std::size_t(index) < items.size();
}

/// Converts a parsed tinygltf model into a Scene; one instance per file.
class GltfReader {
public:
    GltfReader(const tinygltf::Model& model, const std::filesystem::path& path) : model_(model), path_(path) {}

    Scene read();

private:
    [[noreturn]] void fail(const std::string& problem) const {
        throw Error(ErrorKind::Input, path_.string() + ": " + problem);
    }

    std::string nodeName(int index) const;
    void checkRequiredExtensions() const;
    void checkNodeGraph() const;
    std::vector<int> rootNodes() const;
    void readMaterials();
    int textureFor(int gltfTexture, const std::string& materialName);
    int imageTexture(int imageIndex);
    int defaultMaterial();

    glm::mat4 localFromNode(int index) const;
    void walk(int index, const glm::mat4& worldFromParent, int depth);
    void readCamera(int nodeIndex, const glm::mat4& worldFromNode);
    void readLight(int nodeIndex, const glm::mat4& worldFromNode);
    void readPrimitive(int nodeIndex, int meshIndex, int primitiveIndex, const glm::mat4& worldFromObject);
    void checkSceneSize(const std::vector<int>& roots) const;
    AccessorView accessor(int index, const std::string& where, std::initializer_list<int> types,
                          std::initializer_list<int> componentTypes) const;
    std::span<const std::uint8_t> bufferViewBytes(int index, const std::string& where) const;

    const tinygltf::Model& model_;
    std::filesystem::path path_;
    Scene scene_;
    std::vector<int> textureOfImage_;  ///< Scene::textures index per glTF image, -1 = not read yet
    std::vector<bool> visited_;        ///< nodes the walk has reached
    int defaultMaterial_ = -1;
    bool haveCamera_ = false;
    bool haveLight_ = false;
};

std::string GltfReader::nodeName(int index) const {
    std::string s = "node " + std::to_string(index);
    if (inRange(index, model_.nodes) && !model_.nodes[std::size_t(index)].name.empty())
        s += " ('" + model_.nodes[std::size_t(index)].name + "')";
    return s;
}

void GltfReader::checkRequiredExtensions() const {
    // A required extension changes how the data must be read (Draco, meshopt, quantised
    // attributes); reading on without it would give garbage geometry, so say so instead.
    for (const std::string& ext : model_.extensionsRequired) {
        if (ext == "KHR_lights_punctual") continue;
        fail("requires glTF extension " + ext +
             ", which cubetrace does not support (re-export without it, e.g. with gltf-transform)");
    }
}

void GltfReader::checkNodeGraph() const {
    // glTF nodes must form disjoint trees. tinygltf accepts any graph, and a cycle would make
    // the walk recurse forever, so check every node (reachable or not) with an iterative
    // three-colour depth-first search: meeting a node that is still on the stack is a cycle.
    const std::size_t n = model_.nodes.size();
    for (std::size_t i = 0; i < n; ++i)
        for (int child : model_.nodes[i].children)
            if (!inRange(child, model_.nodes))
                fail(nodeName(int(i)) + ": child index " + std::to_string(child) + " is out of range (" +
                     std::to_string(n) + " nodes)");

    enum : std::uint8_t { White, Grey, Black };
    std::vector<std::uint8_t> colour(n, White);
    std::vector<std::pair<std::size_t, std::size_t>> stack;  // node, next child to visit
    for (std::size_t start = 0; start < n; ++start) {
        if (colour[start] != White) continue;
        colour[start] = Grey;
        stack.emplace_back(start, 0);
        while (!stack.empty()) {
            auto& [node, next] = stack.back();
            const std::vector<int>& children = model_.nodes[node].children;
            if (next == children.size()) {
                colour[node] = Black;
                stack.pop_back();
                continue;
            }
            const std::size_t child = std::size_t(children[next++]);
            if (colour[child] == Grey)
                fail("the node hierarchy has a cycle: " + nodeName(int(node)) + " has ancestor " +
                     nodeName(int(child)) + " as its child");
            if (colour[child] == White) {
                colour[child] = Grey;
                stack.emplace_back(child, 0);
            }
        }
    }
}

std::vector<int> GltfReader::rootNodes() const {
    if (!model_.scenes.empty()) {
        const int sceneIndex = model_.defaultScene >= 0 ? model_.defaultScene : 0;
        if (!inRange(sceneIndex, model_.scenes))
            fail("default scene " + std::to_string(sceneIndex) + " is out of range (" +
                 std::to_string(model_.scenes.size()) + " scenes)");
        const std::vector<int>& roots = model_.scenes[std::size_t(sceneIndex)].nodes;
        for (int root : roots)
            if (!inRange(root, model_.nodes))
                fail("scene " + std::to_string(sceneIndex) + ": node index " + std::to_string(root) +
                     " is out of range (" + std::to_string(model_.nodes.size()) + " nodes)");
        return roots;
    }
    // No scene: every node that is nobody's child is a root (the glTF spec leaves the choice
    // to the application; this shows everything).
    std::vector<bool> isChild(model_.nodes.size(), false);
    for (const tinygltf::Node& node : model_.nodes)
        for (int child : node.children) isChild[std::size_t(child)] = true;
    std::vector<int> roots;
    for (std::size_t i = 0; i < model_.nodes.size(); ++i)
        if (!isChild[i]) roots.push_back(int(i));
    return roots;
}

int GltfReader::defaultMaterial() {
    if (defaultMaterial_ < 0) {
        scene_.materials.push_back(loader::defaultMaterial());
        defaultMaterial_ = int(scene_.materials.size()) - 1;
    }
    return defaultMaterial_;
}

void GltfReader::readMaterials() {
    // One cubetrace material per glTF material, same order, so primitive.material indexes both.
    for (std::size_t i = 0; i < model_.materials.size(); ++i) {
        const tinygltf::Material& gm = model_.materials[i];
        const tinygltf::PbrMetallicRoughness& pbr = gm.pbrMetallicRoughness;
        Material m;
        m.name = gm.name.empty() ? "material" + std::to_string(i) : gm.name;
        const std::string where = "material '" + m.name + "'";
        if (pbr.baseColorFactor.size() == 4) {
            m.baseColor = glm::vec4(float(pbr.baseColorFactor[0]), float(pbr.baseColorFactor[1]),
                                    float(pbr.baseColorFactor[2]), float(pbr.baseColorFactor[3]));
        } else if (!pbr.baseColorFactor.empty()) {
            fail(where + ": baseColorFactor has " + std::to_string(pbr.baseColorFactor.size()) +
                 " numbers, expected 4");
        }
        if (pbr.baseColorTexture.index >= 0) {
            m.texture = textureFor(pbr.baseColorTexture.index, m.name);
            if (pbr.baseColorTexture.texCoord < 0)
                fail(where + ": base colour texture's texCoord " + std::to_string(pbr.baseColorTexture.texCoord) + " is negative");
        }
        // A metal with no roughness is what exporters write for a mirror; extras {"mirror": true}
        // marks one explicitly (Blender: custom property "mirror" with "Include custom properties",
        // which Blender writes as the number 1 unless the property is made a boolean).
        const bool polishedMetal = pbr.metallicFactor >= 0.99 && pbr.roughnessFactor <= 0.01;
        bool markedMirror = false;
        if (gm.extras.IsObject() && gm.extras.Has("mirror")) {
            const tinygltf::Value& v = gm.extras.Get("mirror");
            if (v.IsBool())
                markedMirror = v.Get<bool>();
            else if (v.IsNumber())
                markedMirror = v.GetNumberAsDouble() != 0.0;
            else
                loader::warn(path_, where + ": extras \"mirror\" is neither a boolean nor a number; ignored");
        }
        m.mirror = polishedMetal || markedMirror;
        if (m.mirror) m.reflectance = glm::vec3(m.baseColor);  // a metal's F0 is its base colour
        scene_.materials.push_back(std::move(m));
    }
}

int GltfReader::textureFor(int gltfTexture, const std::string& materialName) {
    const auto fallback = [&](const std::string& name, const std::string& why) {
        scene_.textures.push_back(loader::fallbackWithWarning(name, why, path_));
        return int(scene_.textures.size()) - 1;
    };
    if (!inRange(gltfTexture, model_.textures))
        return fallback("texture" + std::to_string(gltfTexture),
                        "material '" + materialName + "' refers to texture " + std::to_string(gltfTexture) +
                            " of " + std::to_string(model_.textures.size()));
    const tinygltf::Texture& texture = model_.textures[std::size_t(gltfTexture)];
    if (!inRange(texture.source, model_.images)) {
        const std::string name = texture.name.empty() ? "texture" + std::to_string(gltfTexture) : texture.name;
        // KHR_texture_basisu and EXT_texture_webp put their image in an extension, not in source.
        return fallback(name, "no PNG or JPEG image source (source " + std::to_string(texture.source) + ")");
    }
    return imageTexture(texture.source);
}

int GltfReader::imageTexture(int imageIndex) {
    if (textureOfImage_.empty()) textureOfImage_.assign(model_.images.size(), -1);
    int& cached = textureOfImage_[std::size_t(imageIndex)];
    if (cached >= 0) return cached;

    const tinygltf::Image& image = model_.images[std::size_t(imageIndex)];
    std::string name = image.name;
    if (name.empty() && !image.uri.empty() && image.uri.rfind("data:", 0) != 0)
        name = std::filesystem::path(image.uri).filename().string();
    if (name.empty()) name = "image" + std::to_string(imageIndex);

    Texture texture;
    if (image.bufferView >= 0) {
        texture = loader::decodeTexture(bufferViewBytes(image.bufferView, "image '" + name + "'"), name, path_);
    } else if (image.as_is && !image.image.empty()) {
        texture = loader::decodeTexture(image.image, name, path_);
    } else {
        // tinygltf keeps only the uri of an external image it could not read.
        texture = loader::fallbackWithWarning(name, image.uri.empty() ? "no image data" : "cannot read " + image.uri,
                                              path_);
    }
    scene_.textures.push_back(std::move(texture));
    cached = int(scene_.textures.size()) - 1;
    return cached;
}

std::span<const std::uint8_t> GltfReader::bufferViewBytes(int index, const std::string& where) const {
    if (!inRange(index, model_.bufferViews))
        fail(where + ": bufferView " + std::to_string(index) + " is out of range (" +
             std::to_string(model_.bufferViews.size()) + " bufferViews)");
    const tinygltf::BufferView& view = model_.bufferViews[std::size_t(index)];
    const std::string viewWhere = where + ": bufferView " + std::to_string(index);
    if (!inRange(view.buffer, model_.buffers))
        fail(viewWhere + ": buffer " + std::to_string(view.buffer) + " is out of range (" +
             std::to_string(model_.buffers.size()) + " buffers)");
    const std::vector<unsigned char>& data = model_.buffers[std::size_t(view.buffer)].data;
    // Written as subtractions so that huge offsets cannot overflow the sum.
    if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset)
        fail(viewWhere + ": bytes " + std::to_string(view.byteOffset) + " + " + std::to_string(view.byteLength) +
             " exceed buffer " + std::to_string(view.buffer) + " of " + std::to_string(data.size()) + " bytes");
    return {data.data() + view.byteOffset, view.byteLength};
}

AccessorView GltfReader::accessor(int index, const std::string& where, std::initializer_list<int> types,
                                  std::initializer_list<int> componentTypes) const {
    if (!inRange(index, model_.accessors))
        fail(where + ": accessor " + std::to_string(index) + " is out of range (" +
             std::to_string(model_.accessors.size()) + " accessors)");
    const tinygltf::Accessor& a = model_.accessors[std::size_t(index)];
    const std::string at = where + " (accessor " + std::to_string(index) + ")";

    if (a.sparse.isSparse)
        fail(at + ": sparse accessors are not supported (re-export with dense data, e.g. gltf-transform)");
    if (std::find(types.begin(), types.end(), a.type) == types.end()) {
        std::string expected;
        for (int t : types) expected += std::string(expected.empty() ? "" : " or ") + typeName(t);
        fail(at + ": type is " + typeName(a.type) + ", expected " + expected);
    }
    if (std::find(componentTypes.begin(), componentTypes.end(), a.componentType) == componentTypes.end()) {
        std::string expected;
        for (int t : componentTypes) expected += std::string(expected.empty() ? "" : " or ") + componentName(t);
        fail(at + ": componentType is " + componentName(a.componentType) + " (" + std::to_string(a.componentType) +
             "), expected " + expected);
    }
    if (a.count == 0) fail(at + ": count is 0");
    if (a.count > loader::kMaxElements)
        fail(at + ": count " + std::to_string(a.count) + " exceeds the limit of " +
             std::to_string(loader::kMaxElements) + " per primitive");
    if (a.bufferView < 0) fail(at + ": has no bufferView (all-zero accessors are not supported)");

    const std::span<const std::uint8_t> bytes = bufferViewBytes(a.bufferView, at);
    const tinygltf::BufferView& view = model_.bufferViews[std::size_t(a.bufferView)];
    const std::size_t elementSize = std::size_t(componentSize(a.componentType)) * std::size_t(componentCount(a.type));
    const std::size_t stride = view.byteStride == 0 ? elementSize : view.byteStride;
    if (stride > 252)  // the glTF maximum; tinygltf checks it too, the arithmetic below relies on it
        fail(at + ": byteStride " + std::to_string(stride) + " of bufferView " + std::to_string(a.bufferView) +
             " exceeds 252");
    if (stride < elementSize)
        fail(at + ": byteStride " + std::to_string(stride) + " of bufferView " + std::to_string(a.bufferView) +
             " is smaller than one element (" + std::to_string(elementSize) + " bytes)");
    // count <= kMaxElements and stride <= 252, so this cannot overflow.
    const std::size_t span = (a.count - 1) * stride + elementSize;
    if (a.byteOffset > bytes.size() || span > bytes.size() - a.byteOffset)
        fail(at + ": " + std::to_string(a.count) + " elements from byte " + std::to_string(a.byteOffset) +
             " need " + std::to_string(span) + " bytes, bufferView " + std::to_string(a.bufferView) + " has " +
             std::to_string(bytes.size()));

    return AccessorView{.data = bytes.data() + a.byteOffset,
                        .count = a.count,
                        .stride = stride,
                        .componentType = a.componentType,
                        .normalized = a.normalized};
}

glm::mat4 GltfReader::localFromNode(int index) const {
    const tinygltf::Node& node = model_.nodes[std::size_t(index)];
    const auto badLength = [&](const char* field, std::size_t got, const char* expected) {
        fail(nodeName(index) + ": " + field + " has " + std::to_string(got) + " numbers, expected " + expected);
    };
    glm::mat4 local(1.0f);
    if (!node.matrix.empty()) {
        if (node.matrix.size() != 16) badLength("matrix", node.matrix.size(), "16");
        local = glm::mat4(glm::make_mat4(node.matrix.data()));  // glTF stores column-major, as glm
    } else {
        glm::mat4 translation(1.0f), rotation(1.0f), scale(1.0f);
        if (!node.translation.empty()) {
            if (node.translation.size() != 3) badLength("translation", node.translation.size(), "3");
            translation = glm::translate(glm::mat4(1.0f), glm::vec3(glm::make_vec3(node.translation.data())));
        }
        if (!node.rotation.empty()) {
            if (node.rotation.size() != 4) badLength("rotation", node.rotation.size(), "4");
            // glTF writes quaternions as x, y, z, w; glm's constructor takes w first.
            glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
            const double len = glm::length(q);
            if (!(len > 0.0) || !std::isfinite(len)) fail(nodeName(index) + ": rotation is not a unit quaternion");
            rotation = glm::mat4(glm::mat4_cast(q / len));  // exporters round; renormalise
        }
        if (!node.scale.empty()) {
            if (node.scale.size() != 3) badLength("scale", node.scale.size(), "3");
            scale = glm::scale(glm::mat4(1.0f), glm::vec3(glm::make_vec3(node.scale.data())));
        }
        local = translation * rotation * scale;
    }
    if (!finite(local)) fail(nodeName(index) + ": non-finite transform");
    return local;
}

void GltfReader::walk(int index, const glm::mat4& worldFromParent, int depth) {
    if (depth > kMaxNodeDepth)
        fail(nodeName(index) + " is nested deeper than " + std::to_string(kMaxNodeDepth) + " levels");
    // With cycles excluded, a second visit means two parents or a root that is also a child;
    // glTF forbids both, and instancing the subtree twice would hide the authoring error.
    if (visited_[std::size_t(index)]) fail(nodeName(index) + " is reached twice (glTF nodes have one parent)");
    visited_[std::size_t(index)] = true;

    const tinygltf::Node& node = model_.nodes[std::size_t(index)];
    const glm::mat4 worldFromNode = worldFromParent * localFromNode(index);

    if (node.mesh >= 0) {
        if (!inRange(node.mesh, model_.meshes))
            fail(nodeName(index) + ": mesh " + std::to_string(node.mesh) + " is out of range (" +
                 std::to_string(model_.meshes.size()) + " meshes)");
        const tinygltf::Mesh& mesh = model_.meshes[std::size_t(node.mesh)];
        for (std::size_t p = 0; p < mesh.primitives.size(); ++p) readPrimitive(index, node.mesh, int(p), worldFromNode);
    } else if (isProbeNode(node)) {
        scene_.probes.push_back(glm::vec3(worldFromNode[3]));
    }
    if (node.camera >= 0) readCamera(index, worldFromNode);
    readLight(index, worldFromNode);

    for (int child : node.children) walk(child, worldFromNode, depth + 1);
}

void GltfReader::readCamera(int nodeIndex, const glm::mat4& worldFromNode) {
    const tinygltf::Node& node = model_.nodes[std::size_t(nodeIndex)];
    if (!inRange(node.camera, model_.cameras))
        fail(nodeName(nodeIndex) + ": camera " + std::to_string(node.camera) + " is out of range (" +
             std::to_string(model_.cameras.size()) + " cameras)");
    const tinygltf::Camera& camera = model_.cameras[std::size_t(node.camera)];
    if (haveCamera_ || camera.type != "perspective") return;

    const double yfov = camera.perspective.yfov;
    if (!(yfov > 0.0 && yfov < std::numbers::pi))
        fail(nodeName(nodeIndex) + ": camera " + std::to_string(node.camera) + ": yfov " + std::to_string(yfov) +
             " is not in (0, pi) radians");
    // A glTF camera looks down its local -Z with +Y up.
    const glm::mat3 worldFromNodeLinear(worldFromNode);
    const glm::vec3 forward = worldFromNodeLinear * glm::vec3(0.0f, 0.0f, -1.0f);
    const glm::vec3 up = worldFromNodeLinear * glm::vec3(0.0f, 1.0f, 0.0f);
    if (!(glm::length(forward) > 0.0f) || !(glm::length(up) > 0.0f))
        fail(nodeName(nodeIndex) + ": camera transform has zero scale");
    scene_.camera.position = glm::vec3(worldFromNode[3]);
    scene_.camera.target = scene_.camera.position + glm::normalize(forward);
    scene_.camera.up = glm::normalize(up);
    scene_.camera.fovYDegrees = float(yfov * 180.0 / std::numbers::pi);
    haveCamera_ = true;
}

void GltfReader::readLight(int nodeIndex, const glm::mat4& worldFromNode) {
    // tinygltf 2.7 parses the model's KHR_lights_punctual light list but leaves a node's
    // reference in node.extensions: {"KHR_lights_punctual": {"light": index}}.
    const tinygltf::Node& node = model_.nodes[std::size_t(nodeIndex)];
    const auto ext = node.extensions.find("KHR_lights_punctual");
    if (ext == node.extensions.end() || !ext->second.IsObject() || !ext->second.Has("light")) return;
    const tinygltf::Value& ref = ext->second.Get("light");
    if (!ref.IsNumber()) fail(nodeName(nodeIndex) + ": KHR_lights_punctual light is not a number");
    // Range-checked as a double: converting 1e300 to int first would be undefined behaviour.
    const double number = ref.GetNumberAsDouble();
    if (!(number >= 0.0 && number < double(model_.lights.size())) || number != std::floor(number))
        fail(nodeName(nodeIndex) + ": light " + (std::ostringstream() << number).str() + " is not an index of the " +
             std::to_string(model_.lights.size()) + " lights");
    const int lightIndex = int(number);
    const tinygltf::Light& light = model_.lights[std::size_t(lightIndex)];
    const bool lamp = light.type == "point" || light.type == "spot";
    if (!lamp && (haveLight_ || light.type != "directional")) return;

    glm::vec3 color(1.0f);
    if (light.color.size() == 3) {
        color = glm::vec3(float(light.color[0]), float(light.color[1]), float(light.color[2]));
    } else if (!light.color.empty()) {
        fail("light " + std::to_string(lightIndex) + ": color has " + std::to_string(light.color.size()) +
             " numbers, expected 3");
    }
    // A directional or spot light shines down its local -Z.
    const glm::vec3 direction = glm::mat3(worldFromNode) * glm::vec3(0.0f, 0.0f, -1.0f);
    if (!(glm::length(direction) > 0.0f)) fail(nodeName(nodeIndex) + ": light transform has zero scale");
    if (lamp) {
        PunctualLight l;
        l.name = !light.name.empty() ? light.name : !node.name.empty() ? node.name : "light " + std::to_string(lightIndex);
        l.position = glm::vec3(worldFromNode[3]);
        l.direction = glm::normalize(direction);
        l.color = color;
        l.intensity = float(light.intensity);
        l.range = float(light.range);
        l.spot = light.type == "spot";
        l.innerConeRadians = float(light.spot.innerConeAngle);
        l.outerConeRadians = float(light.spot.outerConeAngle);
        const std::string where = "light " + std::to_string(lightIndex) + " ('" + l.name + "')";
        if (!(l.intensity >= 0.0f)) fail(where + ": intensity " + std::to_string(l.intensity) + " is not >= 0");
        if (!(l.range >= 0.0f)) fail(where + ": range " + std::to_string(l.range) + " is not >= 0");
        if (l.spot) {
            if (!(l.outerConeRadians > 0.0f && l.outerConeRadians <= 0.5f * float(std::numbers::pi)))
                fail(where + ": spot outerConeAngle " + std::to_string(l.outerConeRadians) + " is not in (0, pi/2]");
            if (!(l.innerConeRadians >= 0.0f && l.innerConeRadians <= l.outerConeRadians))
                fail(where + ": spot innerConeAngle " + std::to_string(l.innerConeRadians) + " is not in [0, outerConeAngle " +
                     std::to_string(l.outerConeRadians) + "]");
            if (l.innerConeRadians == l.outerConeRadians) {
                // The spec asks inner < outer; Blender writes inner = outer for a spot with no
                // blend. A hard-edged cone it is: the falloff over the last 0.1 % of the angle.
                loader::warn(path_, where + ": spot innerConeAngle equals outerConeAngle (the spec asks less); taken as a "
                                            "hard-edged cone");
                l.innerConeRadians = 0.999f * l.outerConeRadians;
            }
        }
        scene_.lamps.push_back(std::move(l));
        return;
    }
    scene_.light.direction = glm::normalize(direction);
    scene_.light.color = color * float(light.intensity);
    haveLight_ = true;
}

void GltfReader::readPrimitive(int nodeIndex, int meshIndex, int primitiveIndex, const glm::mat4& worldFromObject) {
    const tinygltf::Mesh& gm = model_.meshes[std::size_t(meshIndex)];
    const tinygltf::Primitive& prim = gm.primitives[std::size_t(primitiveIndex)];
    Mesh mesh;
    mesh.name = gm.name.empty() ? "mesh" + std::to_string(meshIndex) : gm.name;
    mesh.node = model_.nodes[std::size_t(nodeIndex)].name;
    if (gm.primitives.size() > 1) mesh.name += "#" + std::to_string(primitiveIndex);
    const std::string where = "mesh '" + mesh.name + "'";

    if (!isTriangleMode(prim.mode)) {
        loader::warn(path_, where + ": primitive mode " + std::to_string(prim.mode) + " (points or lines) is not supported; skipped");
        return;
    }

    const auto attribute = [&](const char* name) {
        const auto it = prim.attributes.find(name);
        return it == prim.attributes.end() ? -1 : it->second;
    };
    const int positionAccessor = attribute("POSITION");
    if (positionAccessor < 0) fail(where + ": has no POSITION attribute");
    const AccessorView positions =
        accessor(positionAccessor, where + " POSITION", {TINYGLTF_TYPE_VEC3}, {TINYGLTF_COMPONENT_TYPE_FLOAT});
    const std::size_t n = positions.count;
    mesh.positions.resize(n);
    for (std::size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) mesh.positions[i][c] = readFloat(positions.element(i) + 4 * c);

    const auto sameCount = [&](const AccessorView& view, const char* name) {
        if (view.count != n)
            fail(where + ": " + name + " has " + std::to_string(view.count) + " elements, POSITION has " +
                 std::to_string(n));
    };
    if (const int normalAccessor = attribute("NORMAL"); normalAccessor >= 0) {
        const AccessorView normals =
            accessor(normalAccessor, where + " NORMAL", {TINYGLTF_TYPE_VEC3}, {TINYGLTF_COMPONENT_TYPE_FLOAT});
        sameCount(normals, "NORMAL");
        mesh.normals.resize(n);
        for (std::size_t i = 0; i < n; ++i)
            for (int c = 0; c < 3; ++c) mesh.normals[i][c] = readFloat(normals.element(i) + 4 * c);
    }
    mesh.uvs.assign(n, glm::vec2(0.0f));
    // The set the material's base colour texture names (texCoord; 0 without one).
    const int uvSet = inRange(prim.material, model_.materials)
                          ? std::max(0, model_.materials[std::size_t(prim.material)].pbrMetallicRoughness.baseColorTexture.texCoord)
                          : 0;
    const std::string uvName = "TEXCOORD_" + std::to_string(uvSet);
    if (const int uvAccessor = attribute(uvName.c_str()); uvAccessor >= 0) {
        const AccessorView uvs = accessor(uvAccessor, where + " " + uvName, {TINYGLTF_TYPE_VEC2},
                                          {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                           TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT});
        sameCount(uvs, uvName.c_str());
        if (uvs.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT && !uvs.normalized)
            fail(where + ": " + uvName + " of integer type must be normalized");
        // glTF and cubetrace both put v = 0 at the image's top row: no flip.
        for (std::size_t i = 0; i < n; ++i) mesh.uvs[i] = glm::vec2(readComponent(uvs, i, 0), readComponent(uvs, i, 1));
    } else if (uvSet > 0) {
        loader::warn(path_, where + ": its material's texture uses " + uvName + ", which it does not have; drawn with (0, 0)");
    }

    // The primitive's vertex sequence: its indices, or its vertices in order.
    std::vector<std::uint32_t> sequence;
    if (prim.indices >= 0) {
        const AccessorView indices = accessor(
            prim.indices, where + " indices", {TINYGLTF_TYPE_SCALAR},
            {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
             TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT});
        if (isTriangleList(prim.mode) && indices.count % 3 != 0)
            fail(where + ": index count " + std::to_string(indices.count) + " is not a multiple of 3");
        sequence.resize(indices.count);
        for (std::size_t i = 0; i < indices.count; ++i) {
            const std::uint32_t v = readIndex(indices, i);
            if (v >= n)
                fail(where + ": index " + std::to_string(v) + " at position " + std::to_string(i) +
                     " is out of range (" + std::to_string(n) + " vertices)");
            sequence[i] = v;
        }
    } else {
        if (isTriangleList(prim.mode) && n % 3 != 0)
            fail(where + ": vertex count " + std::to_string(n) + " of a non-indexed primitive is not a multiple of 3");
        sequence.resize(n);
        for (std::size_t i = 0; i < n; ++i) sequence[i] = std::uint32_t(i);
    }
    mesh.indices = triangleList(prim.mode, sequence);
    if (mesh.indices.empty()) {
        loader::warn(path_, where + ": a strip or fan of " + std::to_string(sequence.size()) + " vertices has no triangles; skipped");
        return;
    }
    if (mesh.normals.empty()) {
        // glTF: without normals a primitive is flat shaded. Each triangle gets vertices of its
        // own, so that the smooth normals computed below are its face normal.
        std::vector<glm::vec3> positions;
        std::vector<glm::vec2> uvs;
        positions.reserve(mesh.indices.size());
        uvs.reserve(mesh.indices.size());
        for (std::uint32_t& v : mesh.indices) {
            positions.push_back(mesh.positions[v]);
            uvs.push_back(mesh.uvs[v]);
            v = std::uint32_t(positions.size() - 1);
        }
        mesh.positions = std::move(positions);
        mesh.uvs = std::move(uvs);
    }

    if (prim.material >= 0) {
        if (!inRange(prim.material, model_.materials))
            fail(where + ": material " + std::to_string(prim.material) + " is out of range (" +
                 std::to_string(model_.materials.size()) + " materials)");
        mesh.material = prim.material;  // materials were read 1:1 (readMaterials)
    } else {
        mesh.material = defaultMaterial();
    }

    loader::checkFinite(mesh, path_);
    if (flattens(worldFromObject)) {
        // A zero (or vanishing) scale: normals cannot go through the inverse transpose, which
        // does not exist (they came out NaN, and Embree's reference tracer aborted on the rays).
        // Bake the transform into the positions and take the normals of the flattened shape.
        loader::warn(path_, where + ": its node's transform flattens it (a zero scale); normals are taken from the "
                                    "flattened shape");
        for (glm::vec3& p : mesh.positions) p = glm::vec3(worldFromObject * glm::vec4(p, 1.0f));
        mesh.normals.assign(mesh.positions.size(), glm::vec3(0.0f));
        loader::computeSmoothNormals(mesh);
        mesh.worldFromObject = glm::mat4(1.0f);
    } else {
        loader::computeSmoothNormals(mesh);
        mesh.worldFromObject = worldFromObject;
    }
    if (!worldDataFinite(mesh))
        fail(where + ": its node's transform takes it beyond 32-bit floats (non-finite world positions or normals)");
    scene_.meshes.push_back(std::move(mesh));
}

void GltfReader::checkSceneSize(const std::vector<int>& roots) const {
    // What the walk will allocate, summed before it allocates anything: the vertices and
    // indices of every triangle primitive, once for each node that places its mesh (glTF
    // instancing), so that a small file cannot ask for a huge scene. Counts are taken as the
    // file states them; the walk then checks each against its buffer.
    const auto count = [&](int accessor) {
        return inRange(accessor, model_.accessors)
                   ? std::min(model_.accessors[std::size_t(accessor)].count, loader::kMaxElements)
                   : std::size_t(0);
    };
    std::size_t total = 0;  // <= kMaxSceneElements + 2 * kMaxElements at any time: no overflow
    std::vector<bool> seen(model_.nodes.size(), false);  // a node reached twice fails in the walk
    std::vector<int> stack(roots.rbegin(), roots.rend());
    while (!stack.empty()) {
        const int index = stack.back();
        stack.pop_back();
        if (seen[std::size_t(index)]) continue;
        seen[std::size_t(index)] = true;
        const tinygltf::Node& node = model_.nodes[std::size_t(index)];
        if (inRange(node.mesh, model_.meshes)) {
            for (const tinygltf::Primitive& prim : model_.meshes[std::size_t(node.mesh)].primitives) {
                if (!isTriangleMode(prim.mode)) continue;
                const auto position = prim.attributes.find("POSITION");
                const std::size_t n = position == prim.attributes.end() ? 0 : count(position->second);
                const std::size_t sequence = prim.indices >= 0 ? count(prim.indices) : n;
                // A strip or fan becomes a triangle list (three indices a vertex), and a
                // primitive without normals one vertex per index (flat shaded).
                const std::size_t indices = isTriangleList(prim.mode) ? sequence : 3 * sequence;
                total += (prim.attributes.count("NORMAL") != 0 ? n : indices) + indices;
                if (total > loader::kMaxSceneElements)
                    fail("the meshes hold more than " + std::to_string(loader::kMaxSceneElements) +
                         " vertices and indices together, the limit (counted up to " + nodeName(index) +
                         "; a mesh counts once for every node that places it)");
            }
        }
        for (int child : node.children) stack.push_back(child);
    }
}

Scene GltfReader::read() {
    scene_.name = path_.stem().string();
    checkRequiredExtensions();
    checkNodeGraph();
    readMaterials();
    const std::vector<int> roots = rootNodes();
    checkSceneSize(roots);
    visited_.assign(model_.nodes.size(), false);
    for (int root : roots) walk(root, glm::mat4(1.0f), 1);
    if (scene_.meshes.empty()) fail("contains no triangle meshes");
    if (!haveCamera_) scene_.camera = loader::frameBounds(scene_.worldBounds());
    return std::move(scene_);
}

/// The JSON part of a GLB (its first chunk), for the nesting check; empty when the header is
/// too short to say, and clamped to the bytes there are (tinygltf reports bad lengths).
std::string_view glbJson(std::span<const std::uint8_t> bytes) {
    if (bytes.size() < 20) return {};
    const auto u32 = [&](std::size_t at) {
        return std::uint32_t(bytes[at]) | std::uint32_t(bytes[at + 1]) << 8 | std::uint32_t(bytes[at + 2]) << 16 |
               std::uint32_t(bytes[at + 3]) << 24;  // GLB is little-endian
    };
    const std::size_t length = std::min<std::size_t>(u32(12), bytes.size() - 20);
    return {reinterpret_cast<const char*>(bytes.data() + 20), length};
}

}  // namespace

namespace loader {

Scene parseGltf(std::span<const std::uint8_t> bytes, bool binary, const std::filesystem::path& path) {
    checkJsonDepth(binary ? glbJson(bytes)
                          : std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()),
                   path);
    // tinygltf takes the length as an unsigned int.
    if (bytes.size() > std::size_t(std::numeric_limits<unsigned int>::max()))
        throw Error(ErrorKind::Input, path.string() + ": larger than 4 GiB");

    tinygltf::TinyGLTF parser;
    parser.SetImageLoader(keepEncodedImage, nullptr);
    parser.SetFsCallbacks(tinygltf::FsCallbacks{.FileExists = fileExists,
                                                .ExpandFilePath = expandFilePath,
                                                .ReadWholeFile = readWholeFile,
                                                .WriteWholeFile = refuseWrite,
                                                .user_data = nullptr});
    tinygltf::Model model;
    std::string err, warnings;
    // tinygltf resolves uris against this folder; an empty one would mean the working directory.
    const std::string baseDir = path.has_parent_path() ? path.parent_path().string() : ".";
    bool ok = false;
    try {
        if (binary)
            ok = parser.LoadBinaryFromMemory(&model, &err, &warnings, bytes.data(), unsigned(bytes.size()), baseDir);
        else
            ok = parser.LoadASCIIFromString(&model, &err, &warnings, reinterpret_cast<const char*>(bytes.data()),
                                            unsigned(bytes.size()), baseDir);
    } catch (const std::exception& e) {
        // tinygltf parses with exceptions off, but allocation and std::stoi-like helpers may throw.
        throw Error(ErrorKind::Input, path.string() + ": " + e.what());
    }
    if (!ok) throw Error(ErrorKind::Input, path.string() + ": " + (err.empty() ? "cannot parse glTF" : oneLine(err)));
    if (!warnings.empty()) warn(path, oneLine(warnings));
    if (!err.empty()) warn(path, oneLine(err));  // tinygltf reports some problems without failing
    return GltfReader(model, path).read();
}

}  // namespace loader

Scene loadGltf(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw Error(ErrorKind::Input, path.string() + ": no such file");
    std::string why;
    const std::optional<std::vector<std::uint8_t>> bytes = loader::readRegularFile(path, why);
    if (!bytes) throw Error(ErrorKind::Input, path.string() + ": " + why);
    // Binary by its magic "glTF", whatever the name says (a GLB saved as .gltf failed as JSON).
    const bool magic = bytes->size() >= 4 && std::memcmp(bytes->data(), "glTF", 4) == 0;
    return loader::parseGltf(*bytes, magic || loader::lowerExtension(path) == ".glb", path);
}

}  // namespace cubetrace
