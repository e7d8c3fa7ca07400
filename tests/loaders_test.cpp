// glTF and OBJ loaders: each test writes its own small file into a fresh temporary folder, loads
// it, and checks the scene against values worked out by hand (transforms, normals, uv flip), or
// checks that a malformed file fails with Error(Input) rather than crashing or allocating.
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>
#include <stb/stb_image_write.h>

#include <cubetrace/error.h>
#include <cubetrace/scene.h>

#include "scene/loader_util.h"
#include "testsupport/fuzz_seed.h"
#include "testsupport/temp_dir.h"

namespace {

using cubetrace::Error;
using cubetrace::ErrorKind;
using cubetrace::Scene;
using cubetrace::test::TempDir;
using nlohmann::json;
namespace fs = std::filesystem;

// Loaded floats pass through float32 files and 4x4 products: 1e-5 is ~100 ulp at magnitude 10.
constexpr float kEps = 1e-5f;

void expectNear(const glm::vec3& actual, const glm::vec3& expected, float eps = kEps) {
    EXPECT_NEAR(actual.x, expected.x, eps);
    EXPECT_NEAR(actual.y, expected.y, eps);
    EXPECT_NEAR(actual.z, expected.z, eps);
}

// Every file written here also seeds the loader fuzzers (scripts/fuzz.sh sets the folder).
void writeFile(const fs::path& path, const std::string& text) {
    {
        std::ofstream out(path, std::ios::binary);
        out << text;
        ASSERT_TRUE(out.good()) << path;
    }
    cubetrace::test::saveFuzzSeed(path);
}

void writeFile(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
    {
        std::ofstream out(path, std::ios::binary);
        out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
        ASSERT_TRUE(out.good()) << path;
    }
    cubetrace::test::saveFuzzSeed(path);
}

std::vector<std::uint8_t> pngBytes(int width, int height, int channels, const std::vector<std::uint8_t>& pixels) {
    std::vector<std::uint8_t> out;
    const auto append = [](void* context, void* data, int size) {
        auto* bytes = static_cast<std::vector<std::uint8_t>*>(context);
        bytes->insert(bytes->end(), static_cast<std::uint8_t*>(data), static_cast<std::uint8_t*>(data) + size);
    };
    EXPECT_NE(stbi_write_png_to_func(append, &out, width, height, channels, pixels.data(), width * channels), 0);
    return out;
}

// A 2x2 RGBA image; stb_image_write writes row 0 first, and PNG's first row is the top one.
const std::vector<std::uint8_t> kQuadrants = {
    255, 0, 0, 255, /**/ 0, 255, 0, 255,     // top: red, green
    0, 0, 255, 255, /**/ 255, 255, 255, 255  // bottom: blue, white
};

std::array<std::uint8_t, 4> texel(const cubetrace::Texture& t, int x, int y) {
    const std::size_t i = (std::size_t(y) * std::size_t(t.width) + std::size_t(x)) * 4;
    return {t.rgba[i], t.rgba[i + 1], t.rgba[i + 2], t.rgba[i + 3]};
}

std::string base64(const std::vector<std::uint8_t>& bytes) {
    static const char* const kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (std::size_t i = 0; i < bytes.size(); i += 3) {
        const std::uint32_t b0 = bytes[i];
        const std::uint32_t b1 = i + 1 < bytes.size() ? bytes[i + 1] : 0;
        const std::uint32_t b2 = i + 2 < bytes.size() ? bytes[i + 2] : 0;
        const std::uint32_t triple = (b0 << 16) | (b1 << 8) | b2;
        out += kAlphabet[(triple >> 18) & 63];
        out += kAlphabet[(triple >> 12) & 63];
        out += i + 1 < bytes.size() ? kAlphabet[(triple >> 6) & 63] : '=';
        out += i + 2 < bytes.size() ? kAlphabet[triple & 63] : '=';
    }
    return out;
}

// ---- the reference glTF asset ------------------------------------------------------------

/// A glTF document and its binary buffer, edited by the malformed-file tests before writing.
struct Asset {
    json doc;
    std::vector<std::uint8_t> bin;

    template <typename T>
    void put(std::size_t offset, const T& value) {
        std::memcpy(bin.data() + offset, &value, sizeof value);
    }
};

// Byte layout of Asset::bin.
constexpr std::size_t kQuadPositions = 0;   // 4 x vec3
constexpr std::size_t kQuadNormals = 48;    // 4 x vec3
constexpr std::size_t kQuadUvs = 96;        // 4 x vec2
constexpr std::size_t kQuadIndices = 128;   // 6 x u16
constexpr std::size_t kTriPositions = 140;  // 3 x vec3
constexpr std::size_t kTriIndices = 176;    // 3 x u8
constexpr std::size_t kBinSize = 180;

const float kYfov = 0.8f;
const float kHalfSqrt2 = std::sqrt(0.5f);

/// Two meshes under a translated and scaled parent (one child rotated, one placed by a matrix),
/// a mirror by metallic/roughness, a mirror by extras, a camera, a sun and a probe.
Asset referenceAsset() {
    Asset a;
    a.bin.assign(kBinSize, 0);
    const std::array<glm::vec3, 4> quad = {glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(1, 1, 0),
                                           glm::vec3(0, 1, 0)};
    const std::array<glm::vec2, 4> uvs = {glm::vec2(0, 1), glm::vec2(1, 1), glm::vec2(1, 0), glm::vec2(0, 0)};
    for (int i = 0; i < 4; ++i) {
        a.put(kQuadPositions + 12 * std::size_t(i), quad[std::size_t(i)]);
        a.put(kQuadNormals + 12 * std::size_t(i), glm::vec3(0, 0, 1));
        a.put(kQuadUvs + 8 * std::size_t(i), uvs[std::size_t(i)]);
    }
    const std::array<std::uint16_t, 6> quadIndices = {0, 1, 2, 0, 2, 3};
    a.put(kQuadIndices, quadIndices);
    const std::array<glm::vec3, 3> tri = {glm::vec3(0, 0, 0), glm::vec3(2, 0, 0), glm::vec3(0, 2, 0)};
    a.put(kTriPositions, tri);
    const std::array<std::uint8_t, 3> triIndices = {0, 1, 2};
    a.put(kTriIndices, triIndices);

    const auto view = [](std::size_t offset, std::size_t length) {
        return json{{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length}};
    };
    const auto accessor = [](int view, int componentType, std::size_t count, const char* type) {
        return json{{"bufferView", view}, {"componentType", componentType}, {"count", count}, {"type", type}};
    };
    a.doc = json{
        {"asset", {{"version", "2.0"}}},
        {"scene", 0},
        {"scenes", json::array({{{"nodes", {0, 3, 4}}}})},
        {"nodes",
         json::array({
             {{"name", "parent"}, {"translation", {1, 2, 3}}, {"scale", {2, 2, 2}}, {"children", {1, 2, 5}}},
             {{"name", "child"}, {"mesh", 0}, {"translation", {0, 0, -1}},
              {"rotation", {0, kHalfSqrt2, 0, kHalfSqrt2}}},  // +90 degrees about Y
             {{"name", "triNode"}, {"mesh", 1}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 0, 0, 1}}},
             {{"name", "cam"}, {"camera", 0}, {"translation", {0, 1, 10}}},
             {{"name", "sun"},
              {"rotation", {-kHalfSqrt2, 0, 0, kHalfSqrt2}},  // -90 degrees about X: -Z turns to -Y
              {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}},
             {{"name", "probeA"}, {"translation", {0.5, 0, 0}}},
         })},
        {"meshes",
         json::array({
             {{"name", "quad"},
              {"primitives",
               json::array({{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 2}}},
                             {"indices", 3},
                             {"material", 0}}})}},
             {{"name", "tri"},
              {"primitives", json::array({{{"attributes", {{"POSITION", 4}}}, {"material", 1}, {"mode", 4}},
                                          {{"attributes", {{"POSITION", 4}}}, {"indices", 5}}})}},
         })},
        {"materials",
         json::array({
             {{"name", "chrome"},
              {"pbrMetallicRoughness",
               {{"baseColorFactor", {0.9, 0.8, 0.7, 1.0}}, {"metallicFactor", 1.0}, {"roughnessFactor", 0.0}}}},
             {{"name", "marked"},
              {"pbrMetallicRoughness",
               {{"baseColorFactor", {0.5, 0.6, 0.7, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}},
              {"extras", {{"mirror", true}}}},
             {{"name", "matte"}, {"pbrMetallicRoughness", {{"metallicFactor", 0.0}, {"roughnessFactor", 0.5}}}},
         })},
        {"cameras", json::array({{{"type", "perspective"},
                                  {"perspective", {{"yfov", kYfov}, {"znear", 0.1}, {"aspectRatio", 1.5}}}}})},
        {"extensionsUsed", {"KHR_lights_punctual"}},
        {"extensions",
         {{"KHR_lights_punctual",
           {{"lights", json::array({{{"type", "directional"}, {"color", {1.0, 0.5, 0.25}}, {"intensity", 2.0}}})}}}}},
        {"buffers", json::array({{{"byteLength", kBinSize}}})},
        {"bufferViews", json::array({view(kQuadPositions, 48), view(kQuadNormals, 48), view(kQuadUvs, 32),
                                     view(kQuadIndices, 12), view(kTriPositions, 36), view(kTriIndices, 3)})},
        {"accessors", json::array({accessor(0, 5126, 4, "VEC3"), accessor(1, 5126, 4, "VEC3"),
                                   accessor(2, 5126, 4, "VEC2"), accessor(3, 5123, 6, "SCALAR"),
                                   accessor(4, 5126, 3, "VEC3"), accessor(5, 5121, 3, "SCALAR")})},
    };
    return a;
}

/// Writes the asset as .gltf with the buffer embedded as a base64 data URI.
fs::path writeGltf(const TempDir& dir, Asset asset, const std::string& name = "scene.gltf") {
    asset.doc["buffers"][0]["byteLength"] = asset.bin.size();
    asset.doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(asset.bin);
    const fs::path path = dir / name;
    writeFile(path, asset.doc.dump(2));
    return path;
}

/// Writes the asset as a GLB container: 12-byte header, JSON chunk, BIN chunk, each chunk
/// padded to 4 bytes (JSON with spaces, BIN with zeros) as the glTF spec requires.
std::vector<std::uint8_t> glbBytes(Asset asset) {
    while (asset.bin.size() % 4 != 0) asset.bin.push_back(0);
    asset.doc["buffers"][0]["byteLength"] = asset.bin.size();
    std::string text = asset.doc.dump();
    while (text.size() % 4 != 0) text += ' ';
    const std::size_t total = 12 + 8 + text.size() + 8 + asset.bin.size();
    std::vector<std::uint8_t> out;
    out.reserve(total);
    const auto u32 = [&](std::uint32_t v) {
        for (int i = 0; i < 4; ++i) out.push_back(std::uint8_t(v >> (8 * i)));  // little-endian
    };
    u32(0x46546C67);  // "glTF"
    u32(2);
    u32(std::uint32_t(total));
    u32(std::uint32_t(text.size()));
    u32(0x4E4F534A);  // "JSON"
    for (char c : text) out.push_back(std::uint8_t(c));
    u32(std::uint32_t(asset.bin.size()));
    u32(0x004E4942);  // "BIN\0"
    for (std::uint8_t b : asset.bin) out.push_back(b);
    return out;
}

/// Loads and expects Error(Input) whose message names the file; returns the message.
std::string expectInputError(const std::function<Scene()>& load, const fs::path& path) {
    try {
        load();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Input) << e.what();
        EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "expected cubetrace::Error, got " << e.what();
        return {};
    }
    ADD_FAILURE() << path << " loaded, expected Error(Input)";
    return {};
}

std::string expectGltfError(const fs::path& path) {
    return expectInputError([&] { return cubetrace::loadGltf(path); }, path);
}

std::string expectObjError(const fs::path& path) {
    return expectInputError([&] { return cubetrace::loadObj(path); }, path);
}

#define EXPECT_CONTAINS(haystack, needle) \
    EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "in: " << (haystack)

/// Checks everything the reference asset defines; shared by the .gltf and .glb tests.
void checkReferenceScene(const Scene& scene) {
    EXPECT_EQ(scene.name, "scene");
    ASSERT_EQ(scene.meshes.size(), 3u);  // depth-first: child (quad), then triNode (two primitives)
    const cubetrace::Mesh& quad = scene.meshes[0];
    const cubetrace::Mesh& tri0 = scene.meshes[1];
    const cubetrace::Mesh& tri1 = scene.meshes[2];
    EXPECT_EQ(quad.name, "quad");
    EXPECT_EQ(tri0.name, "tri#0");
    EXPECT_EQ(tri1.name, "tri#1");

    // World transforms: parent T(1,2,3) S(2), child T(0,0,-1) R_y(90).
    const glm::mat4 parent = glm::scale(glm::translate(glm::mat4(1.0f), glm::vec3(1, 2, 3)), glm::vec3(2.0f));
    const glm::mat4 child = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, -1)) *
                            glm::mat4_cast(glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 1, 0)));
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) EXPECT_NEAR(quad.worldFromObject[c][r], (parent * child)[c][r], kEps);
    // By hand: (1,0,0) -R_y(90)-> (0,0,-1) -T-> (0,0,-2) -S-> (0,0,-4) -T-> (1,2,-1).
    ASSERT_EQ(quad.positions.size(), 4u);
    expectNear(glm::vec3(quad.worldFromObject * glm::vec4(quad.positions[1], 1.0f)), glm::vec3(1, 2, -1));
    // triNode's matrix translates by (5,0,0): (2,0,0) -> (7,0,0) -> S (14,0,0) -> T (15,2,3).
    expectNear(glm::vec3(tri0.worldFromObject * glm::vec4(tri0.positions[1], 1.0f)), glm::vec3(15, 2, 3));

    // Attributes and indices.
    EXPECT_EQ(quad.indices, (std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3}));
    for (const glm::vec3& n : quad.normals) expectNear(n, glm::vec3(0, 0, 1));
    ASSERT_EQ(quad.uvs.size(), 4u);
    EXPECT_EQ(quad.uvs[0], glm::vec2(0, 1));  // glTF uvs are kept: no flip
    EXPECT_EQ(tri0.indices, (std::vector<std::uint32_t>{0, 1, 2}));  // non-indexed -> 0..n-1
    EXPECT_EQ(tri1.indices, (std::vector<std::uint32_t>{0, 1, 2}));  // u8 indices
    ASSERT_EQ(tri0.normals.size(), 3u);
    for (const glm::vec3& n : tri0.normals) expectNear(n, glm::vec3(0, 0, 1));  // computed: CCW in XY
    for (const glm::vec2& uv : tri0.uvs) EXPECT_EQ(uv, glm::vec2(0.0f));      // no TEXCOORD_0

    // Materials: the three of the file, then "default" for the primitive that names none.
    ASSERT_EQ(scene.materials.size(), 4u);
    EXPECT_EQ(scene.materials[0].name, "chrome");
    EXPECT_TRUE(scene.materials[0].mirror);  // metallic 1, roughness 0
    expectNear(scene.materials[0].reflectance, glm::vec3(0.9f, 0.8f, 0.7f));
    EXPECT_TRUE(scene.materials[1].mirror);  // extras {"mirror": true}
    expectNear(scene.materials[1].reflectance, glm::vec3(0.5f, 0.6f, 0.7f));
    EXPECT_FALSE(scene.materials[2].mirror);
    EXPECT_EQ(scene.materials[3].name, "default");
    EXPECT_FALSE(scene.materials[3].mirror);
    EXPECT_EQ(quad.material, 0);
    EXPECT_EQ(tri0.material, 1);
    EXPECT_EQ(tri1.material, 3);
    EXPECT_EQ(scene.mirrorCount(), 2u);

    // Camera at the node's origin, looking down its -Z.
    expectNear(scene.camera.position, glm::vec3(0, 1, 10));
    expectNear(scene.camera.target, glm::vec3(0, 1, 9));
    expectNear(scene.camera.up, glm::vec3(0, 1, 0));
    EXPECT_NEAR(scene.camera.fovYDegrees, glm::degrees(kYfov), 1e-3f);

    // Sun: -Z rotated -90 degrees about X is -Y; colour times intensity.
    expectNear(scene.light.direction, glm::vec3(0, -1, 0));
    expectNear(scene.light.color, glm::vec3(2.0f, 1.0f, 0.5f));

    // Probe: parent applied to (0.5,0,0) -> (1,0,0) -> (2,2,3).
    ASSERT_EQ(scene.probes.size(), 1u);
    expectNear(scene.probes[0], glm::vec3(2, 2, 3));

    EXPECT_NO_THROW(cubetrace::validateScene(scene));
}

// ---- glTF ----------------------------------------------------------------------------------

TEST(GltfLoaderTest, LoadsHierarchyMaterialsCameraLightAndProbes) {
    TempDir dir;
    const Scene scene = cubetrace::loadGltf(writeGltf(dir, referenceAsset()));
    checkReferenceScene(scene);
}

TEST(GltfLoaderTest, PointAndSpotLightsBecomeLampsBesideTheSun) {
    TempDir dir;
    Asset a = referenceAsset();
    json& lights = a.doc["extensions"]["KHR_lights_punctual"]["lights"];
    lights.push_back({{"type", "point"}, {"name", "streetlight"}, {"intensity", 500.0}, {"range", 30.0}});
    lights.push_back({{"type", "spot"}, {"color", {1.0, 0.9, 0.8}}, {"intensity", 2000.0},
                      {"spot", {{"innerConeAngle", 0.1}, {"outerConeAngle", 0.3}}}});
    const int first = int(a.doc["nodes"].size());
    a.doc["nodes"].push_back({{"name", "lampA"}, {"translation", {1, 5, -2}}, {"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}});
    a.doc["nodes"].push_back({{"name", "headlamp"},
                              {"translation", {0, 1, 3}},
                              {"rotation", {0, 1, 0, 0}},  // 180 degrees about Y: -Z turns to +Z
                              {"extensions", {{"KHR_lights_punctual", {{"light", 2}}}}}});
    a.doc["scenes"][0]["nodes"].push_back(first);
    a.doc["scenes"][0]["nodes"].push_back(first + 1);
    const Scene scene = cubetrace::loadGltf(writeGltf(dir, a));
    expectNear(scene.light.color, glm::vec3(2.0f, 1.0f, 0.5f));  // the directional light still shades
    ASSERT_EQ(scene.lamps.size(), 2u);
    EXPECT_EQ(scene.lamps[0].name, "streetlight");
    expectNear(scene.lamps[0].position, glm::vec3(1, 5, -2));
    EXPECT_FLOAT_EQ(scene.lamps[0].intensity, 500.0f);
    EXPECT_FLOAT_EQ(scene.lamps[0].range, 30.0f);
    EXPECT_FALSE(scene.lamps[0].spot);
    EXPECT_EQ(scene.lamps[1].name, "headlamp");  // unnamed light: its node's name
    EXPECT_TRUE(scene.lamps[1].spot);
    expectNear(scene.lamps[1].direction, glm::vec3(0, 0, 1));
    expectNear(scene.lamps[1].color, glm::vec3(1.0f, 0.9f, 0.8f));
    EXPECT_FLOAT_EQ(scene.lamps[1].innerConeRadians, 0.1f);
    EXPECT_FLOAT_EQ(scene.lamps[1].outerConeRadians, 0.3f);
    // A cone that opens wider than a hemisphere is refused, naming the light.
    lights[2]["spot"]["outerConeAngle"] = 2.0;
    EXPECT_CONTAINS(expectGltfError(writeGltf(dir, a, "bad.gltf")), "light 2");
}

/// Appends a tightly packed accessor of `data` to the asset's buffer; returns its index.
template <typename T, std::size_t N>
int appendAccessor(Asset& a, const std::array<T, N>& data, int componentType, const char* type) {
    while (a.bin.size() % 4 != 0) a.bin.push_back(0);
    const std::size_t offset = a.bin.size();
    a.bin.resize(offset + sizeof data);
    a.put(offset, data);
    a.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", sizeof data}});
    a.doc["accessors"].push_back({{"bufferView", a.doc["bufferViews"].size() - 1},
                                  {"componentType", componentType},
                                  {"count", N / (type == std::string("SCALAR") ? 1 : type == std::string("VEC2") ? 2 : 3)},
                                  {"type", type}});
    return int(a.doc["accessors"].size()) - 1;
}

/// The reference asset plus, as the last root, a node "roofNode" with mesh "roof": four corners
/// of a unit tetrahedron, no NORMAL, drawn with `mode` from `indices`.
Asset withRoof(int mode, const std::array<std::uint16_t, 6>& indices, std::size_t indexCount) {
    Asset a = referenceAsset();
    const std::array<float, 12> corners = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    const int positions = appendAccessor(a, corners, 5126, "VEC3");
    const int index = appendAccessor(a, indices, 5123, "SCALAR");
    a.doc["accessors"][std::size_t(index)]["count"] = indexCount;
    a.doc["meshes"].push_back({{"name", "roof"},
                               {"primitives", json::array({{{"attributes", {{"POSITION", positions}}}, {"indices", index}, {"mode", mode}}})}});
    a.doc["nodes"].push_back({{"name", "roofNode"}, {"mesh", a.doc["meshes"].size() - 1}});
    a.doc["scenes"][0]["nodes"].push_back(a.doc["nodes"].size() - 1);
    return a;
}

/// The triangles of a mesh as corner positions, in order.
std::vector<std::array<glm::vec3, 3>> triangles(const cubetrace::Mesh& mesh) {
    std::vector<std::array<glm::vec3, 3>> out;
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3)
        out.push_back({mesh.positions[mesh.indices[t]], mesh.positions[mesh.indices[t + 1]], mesh.positions[mesh.indices[t + 2]]});
    return out;
}

TEST(GltfLoaderTest, PrimitiveWithoutNormalsIsFlatShaded) {
    // The glTF spec: without NORMAL, flat normals. Two faces share the edge 0-1; smooth normals
    // would bend both corners of that edge to (0, 0.71, 0.71).
    TempDir dir;
    const Scene scene = cubetrace::loadGltf(writeGltf(dir, withRoof(4, {0, 1, 2, 0, 3, 1}, 6)));
    ASSERT_EQ(scene.meshes.size(), 4u);
    const cubetrace::Mesh& roof = scene.meshes[3];
    EXPECT_EQ(roof.name, "roof");
    EXPECT_EQ(roof.positions.size(), 6u) << "a vertex of its own for each corner of each face";
    const std::array<glm::vec3, 2> faces = {glm::vec3(0, 0, 1), glm::vec3(0, 1, 0)};
    for (std::size_t k = 0; k < 6; ++k) expectNear(roof.normals[roof.indices[k]], faces[k / 3]);
    expectNear(roof.positions[roof.indices[4]], glm::vec3(0, 0, 1));
}

TEST(GltfLoaderTest, TriangleStripsAndFansBecomeTriangleListsWithTheirWinding) {
    TempDir dir;
    const glm::vec3 v0(0, 0, 0), v1(1, 0, 0), v2(0, 1, 0), v3(0, 0, 1);
    // Strip 0 1 2 3: (0, 1, 2) and, for odd i, (2, 1, 3).
    const Scene strip = cubetrace::loadGltf(writeGltf(dir, withRoof(5, {0, 1, 2, 3, 0, 0}, 4), "strip.gltf"));
    ASSERT_EQ(strip.meshes.size(), 4u);
    const auto s = triangles(strip.meshes[3]);
    ASSERT_EQ(s.size(), 2u);
    for (int c = 0; c < 3; ++c) {
        expectNear(s[0][std::size_t(c)], std::array{v0, v1, v2}[std::size_t(c)]);
        expectNear(s[1][std::size_t(c)], std::array{v2, v1, v3}[std::size_t(c)]);
    }
    // Fan 0 1 2 3: (1, 2, 0) and (2, 3, 0).
    const Scene fan = cubetrace::loadGltf(writeGltf(dir, withRoof(6, {0, 1, 2, 3, 0, 0}, 4), "fan.gltf"));
    const auto f = triangles(fan.meshes[3]);
    ASSERT_EQ(f.size(), 2u);
    for (int c = 0; c < 3; ++c) {
        expectNear(f[0][std::size_t(c)], std::array{v1, v2, v0}[std::size_t(c)]);
        expectNear(f[1][std::size_t(c)], std::array{v2, v3, v0}[std::size_t(c)]);
    }
    // Fewer than three vertices: no triangles, skipped with a warning; the file still loads.
    ::testing::internal::CaptureStderr();
    const Scene empty = cubetrace::loadGltf(writeGltf(dir, withRoof(5, {0, 1, 0, 0, 0, 0}, 2), "short.gltf"));
    EXPECT_CONTAINS(::testing::internal::GetCapturedStderr(), "no triangles");
    EXPECT_EQ(empty.meshes.size(), 3u);
}

TEST(GltfLoaderTest, GlbSavedAsGltfLoadsByItsMagic) {
    TempDir dir;
    const fs::path path = dir / "scene.gltf";  // a GLB under the other extension
    writeFile(path, glbBytes(referenceAsset()));
    checkReferenceScene(cubetrace::loadGltf(path));
}

TEST(GltfLoaderTest, SpotWithInnerConeEqualToOuterIsAHardEdgedCone) {
    // What Blender writes for a spot with no blend; the spec asks inner < outer.
    TempDir dir;
    Asset a = referenceAsset();
    a.doc["extensions"]["KHR_lights_punctual"]["lights"].push_back(
        {{"type", "spot"}, {"name", "hard"}, {"spot", {{"innerConeAngle", 0.4}, {"outerConeAngle", 0.4}}}});
    a.doc["nodes"].push_back({{"name", "lamp"}, {"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}});
    a.doc["scenes"][0]["nodes"].push_back(a.doc["nodes"].size() - 1);
    ::testing::internal::CaptureStderr();
    const Scene scene = cubetrace::loadGltf(writeGltf(dir, a));
    EXPECT_CONTAINS(::testing::internal::GetCapturedStderr(), "hard-edged");
    ASSERT_EQ(scene.lamps.size(), 1u);
    EXPECT_FLOAT_EQ(scene.lamps[0].outerConeRadians, 0.4f);
    EXPECT_LT(scene.lamps[0].innerConeRadians, 0.4f);
    EXPECT_GT(scene.lamps[0].innerConeRadians, 0.399f);
    // Inner past outer is still refused, naming the field.
    a.doc["extensions"]["KHR_lights_punctual"]["lights"][1]["spot"]["innerConeAngle"] = 0.5;
    EXPECT_CONTAINS(expectGltfError(writeGltf(dir, a, "bad.gltf")), "innerConeAngle");
}

TEST(GltfLoaderTest, ProbesAreEmptyLeafNodesNamedProbeInAnyCase) {
    TempDir dir;
    Asset a = referenceAsset();
    const std::size_t first = a.doc["nodes"].size();
    a.doc["nodes"].push_back({{"name", "probes"}, {"translation", {0, 5, 0}}, {"children", {first + 1, first + 2}}});
    a.doc["nodes"].push_back({{"name", "Probe.001"}, {"translation", {1, 0, 0}}});
    a.doc["nodes"].push_back({{"name", "PROBE_B"}, {"translation", {0, 0, 1}}});
    a.doc["scenes"][0]["nodes"].push_back(first);
    const Scene scene = cubetrace::loadGltf(writeGltf(dir, a));
    ASSERT_EQ(scene.probes.size(), 3u) << "probeA and the two children, not their group";
    expectNear(scene.probes[1], glm::vec3(1, 5, 0));
    expectNear(scene.probes[2], glm::vec3(0, 5, 1));
}

TEST(GltfLoaderTest, ExtrasMirrorMayBeANumber) {
    // Blender writes a custom property "mirror" as the number 1 unless it is made a boolean.
    TempDir dir;
    Asset a = referenceAsset();
    a.doc["materials"][2]["extras"] = {{"mirror", 1}};
    a.doc["materials"][1]["extras"] = {{"mirror", 0}};
    const Scene scene = cubetrace::loadGltf(writeGltf(dir, a));
    EXPECT_FALSE(scene.materials[1].mirror);
    EXPECT_TRUE(scene.materials[2].mirror);
}

TEST(GltfLoaderTest, MirrorNamesMatchAMeshsPartsAndItsNode) {
    TempDir dir;
    Asset a = referenceAsset();
    a.doc["materials"][0]["pbrMetallicRoughness"]["metallicFactor"] = 0.0;  // no mirrors of the file's own
    a.doc["materials"][1].erase("extras");
    const Scene loaded = cubetrace::loadGltf(writeGltf(dir, a));
    const auto mirrors = [&](const std::vector<std::string>& names) {
        Scene scene = loaded;
        cubetrace::applyMirrorNames(scene, names);
        std::string out;
        for (const cubetrace::Mesh& mesh : scene.meshes)
            out += scene.materials.at(std::size_t(mesh.material)).mirror ? "M" : "-";
        return out;
    };
    EXPECT_EQ(loaded.meshes[1].name, "tri#0");
    EXPECT_EQ(loaded.meshes[1].node, "triNode");
    EXPECT_EQ(mirrors({}), "---");
    EXPECT_EQ(mirrors({"tri#1"}), "--M");
    EXPECT_EQ(mirrors({"tri"}), "-MM");  // both primitives of mesh "tri"
    EXPECT_EQ(mirrors({"triNode"}), "-MM");
    EXPECT_EQ(mirrors({"child"}), "M--");  // the quad's node
    EXPECT_THROW(mirrors({"tr"}), Error);
    Scene unnamed = loaded;
    for (cubetrace::Mesh& mesh : unnamed.meshes) mesh.node.clear();
    EXPECT_THROW(cubetrace::applyMirrorNames(unnamed, {""}), Error) << "an empty node name matches nothing";
}

TEST(GltfLoaderTest, LoadsGlbWithEmbeddedGreyImage) {
    TempDir dir;
    Asset asset = referenceAsset();
    // A one-channel PNG in the BIN chunk, used by "matte": checks bufferView images and the
    // expansion of grey to RGBA.
    const std::vector<std::uint8_t> png = pngBytes(2, 1, 1, {10, 200});
    const std::size_t offset = asset.bin.size();
    asset.bin.insert(asset.bin.end(), png.begin(), png.end());
    asset.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", png.size()}});
    asset.doc["images"] = json::array({{{"bufferView", 6}, {"mimeType", "image/png"}, {"name", "greyimage"}}});
    asset.doc["textures"] = json::array({{{"source", 0}}});
    asset.doc["materials"][2]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
    const fs::path path = dir / "scene.GLB";  // the extension is matched case-insensitively
    writeFile(path, glbBytes(asset));

    const Scene scene = cubetrace::loadGltf(path);
    checkReferenceScene(scene);
    ASSERT_EQ(scene.materials[2].texture, 0);
    ASSERT_EQ(scene.textures.size(), 1u);
    const cubetrace::Texture& t = scene.textures[0];
    EXPECT_EQ(t.name, "greyimage");
    ASSERT_EQ(t.width, 2);
    ASSERT_EQ(t.height, 1);
    EXPECT_EQ(texel(t, 0, 0), (std::array<std::uint8_t, 4>{10, 10, 10, 255}));
    EXPECT_EQ(texel(t, 1, 0), (std::array<std::uint8_t, 4>{200, 200, 200, 255}));
}

/// The reference asset with material 0's base colour texture `tex.png` (the 2x2 quadrants,
/// written into `dir`), as `baseColorTexture` names it.
Asset withExternalTexture(const TempDir& dir, const json& baseColorTexture) {
    writeFile(dir / "tex.png", pngBytes(2, 2, 4, kQuadrants));
    Asset asset = referenceAsset();
    asset.doc["images"] = json::array({{{"uri", "tex.png"}}});
    asset.doc["textures"] = json::array({{{"source", 0}}});
    asset.doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = baseColorTexture;
    return asset;
}

TEST(GltfLoaderTest, LoadsExternalTextureWithRowZeroAtTheTop) {
    TempDir dir;
    const Asset asset = withExternalTexture(dir, {{"index", 0}});
    const Scene scene = cubetrace::loadGltf(writeGltf(dir, asset));
    ASSERT_EQ(scene.textures.size(), 1u);
    EXPECT_EQ(scene.materials[0].texture, 0);
    const cubetrace::Texture& t = scene.textures[0];
    EXPECT_EQ(t.name, "tex.png");
    ASSERT_EQ(t.width, 2);
    ASSERT_EQ(t.height, 2);
    EXPECT_EQ(texel(t, 0, 0), (std::array<std::uint8_t, 4>{255, 0, 0, 255}));
    EXPECT_EQ(texel(t, 1, 1), (std::array<std::uint8_t, 4>{255, 255, 255, 255}));
}

TEST(GltfLoaderTest, TextureCoordinatesAreTheSetTheMaterialsTextureNames) {
    TempDir dir;
    Asset asset = withExternalTexture(dir, {{"index", 0}, {"texCoord", 1}});
    const std::array<float, 8> second = {0.5f, 0.25f, 0, 0, 0, 0, 0, 0};
    const int set1 = appendAccessor(asset, second, 5126, "VEC2");
    asset.doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_1"] = set1;
    const Scene scene = cubetrace::loadGltf(writeGltf(dir, asset));
    EXPECT_EQ(scene.meshes[0].uvs[0], glm::vec2(0.5f, 0.25f)) << "TEXCOORD_1, not TEXCOORD_0's (0, 1)";
    // A set the primitive lacks: (0, 0), with a warning.
    asset.doc["meshes"][0]["primitives"][0]["attributes"].erase("TEXCOORD_1");
    ::testing::internal::CaptureStderr();
    const Scene lacking = cubetrace::loadGltf(writeGltf(dir, asset, "lacking.gltf"));
    EXPECT_CONTAINS(::testing::internal::GetCapturedStderr(), "TEXCOORD_1");
    EXPECT_EQ(lacking.meshes[0].uvs[0], glm::vec2(0.0f));
}

TEST(GltfLoaderTest, MissingTextureLoadsWithFallbackAndWarning) {
    TempDir dir;
    Asset asset = referenceAsset();
    asset.doc["images"] = json::array({{{"uri", "nope.png"}}});
    asset.doc["textures"] = json::array({{{"source", 0}}});
    asset.doc["materials"][2]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
    const fs::path path = writeGltf(dir, asset);
    ::testing::internal::CaptureStderr();
    const Scene scene = cubetrace::loadGltf(path);
    const std::string log = ::testing::internal::GetCapturedStderr();
    EXPECT_CONTAINS(log, "warning: " + path.string() + ": texture nope.png: ");
    EXPECT_CONTAINS(log, "; using fallback");
    ASSERT_EQ(scene.textures.size(), 1u);
    const cubetrace::Texture expected = cubetrace::fallbackTexture("nope.png");
    EXPECT_EQ(scene.textures[0].name, expected.name);
    EXPECT_EQ(scene.textures[0].width, expected.width);
    EXPECT_EQ(scene.textures[0].rgba, expected.rgba);
    EXPECT_EQ(scene.materials[2].texture, 0);
}

TEST(GltfLoaderTest, OversizedTextureIsRefusedBeforeDecoding) {
    TempDir dir;
    // A 1x1 PNG whose header claims 17000 x 16: stb reads the size without checking the CRC.
    // (Bigger claims, over 2^30 bytes, stb itself refuses while reading the header.)
    std::vector<std::uint8_t> png = pngBytes(1, 1, 4, {1, 2, 3, 4});
    const auto be32 = [&](std::size_t at, std::uint32_t v) {
        for (int i = 0; i < 4; ++i) png[at + std::size_t(i)] = std::uint8_t(v >> (24 - 8 * i));
    };
    be32(16, 17000);  // IHDR width
    be32(20, 16);  // IHDR height
    writeFile(dir / "huge.png", png);
    Asset asset = referenceAsset();
    asset.doc["images"] = json::array({{{"uri", "huge.png"}}});
    asset.doc["textures"] = json::array({{{"source", 0}}});
    asset.doc["materials"][2]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
    ::testing::internal::CaptureStderr();
    const Scene scene = cubetrace::loadGltf(writeGltf(dir, asset));
    const std::string log = ::testing::internal::GetCapturedStderr();
    EXPECT_CONTAINS(log, "17000x16");
    ASSERT_EQ(scene.textures.size(), 1u);
    EXPECT_EQ(scene.textures[0].rgba, cubetrace::fallbackTexture("huge.png").rgba);
}

TEST(GltfLoaderTest, NoSceneUsesAllRootsAndNoCameraFramesTheBounds) {
    TempDir dir;
    Asset asset = referenceAsset();
    asset.doc.erase("scene");
    asset.doc.erase("scenes");
    asset.doc["nodes"][3].erase("camera");
    const Scene scene = cubetrace::loadGltf(writeGltf(dir, asset));
    EXPECT_EQ(scene.meshes.size(), 3u);
    expectNear(scene.light.direction, glm::vec3(0, -1, 0));  // node 4 is a root, found without a scene
    const cubetrace::Bounds bounds = scene.worldBounds();
    expectNear(scene.camera.target, bounds.center());
    EXPECT_GT(glm::length(scene.camera.position - scene.camera.target), 0.5f * glm::length(bounds.extent()));
}

TEST(GltfLoaderTest, SkipsNonTrianglePrimitivesWithWarning) {
    TempDir dir;
    Asset asset = referenceAsset();
    asset.doc["meshes"][1]["primitives"][1]["mode"] = 1;  // LINES
    ::testing::internal::CaptureStderr();
    const Scene scene = cubetrace::loadGltf(writeGltf(dir, asset));
    const std::string log = ::testing::internal::GetCapturedStderr();
    EXPECT_CONTAINS(log, "tri#1");
    EXPECT_EQ(scene.meshes.size(), 2u);
}

TEST(GltfLoaderTest, MissingFileIsInputError) {
    TempDir dir;
    EXPECT_CONTAINS(expectGltfError(dir / "absent.gltf"), "no such file");
    expectGltfError(dir / "absent.glb");
}

TEST(GltfLoaderTest, TruncatedGlbIsInputError) {
    TempDir dir;
    std::vector<std::uint8_t> bytes = glbBytes(referenceAsset());
    const fs::path path = dir / "cut.glb";
    for (std::size_t size : {bytes.size() / 2, bytes.size() - 8, std::size_t(10)}) {
        writeFile(path, std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + std::ptrdiff_t(size)));
        const std::string message = expectGltfError(path);
        EXPECT_EQ(message.find('\n'), std::string::npos) << "tinygltf's text is condensed to one line";
    }
}

TEST(GltfLoaderTest, MalformedJsonIsInputError) {
    TempDir dir;
    writeFile(dir / "bad.gltf", std::string("{\"asset\": {\"version\": \"2.0\"},"));
    expectGltfError(dir / "bad.gltf");
}

TEST(GltfLoaderTest, OutOfRangeIndexIsInputError) {
    TempDir dir;
    Asset asset = referenceAsset();
    asset.put(kQuadIndices + 2 * 4, std::uint16_t(7));  // 4 vertices
    const std::string message = expectGltfError(writeGltf(dir, asset));
    EXPECT_CONTAINS(message, "quad");
    EXPECT_CONTAINS(message, "index 7");
}

TEST(GltfLoaderTest, CyclicNodesAreInputError) {
    TempDir dir;
    Asset asset = referenceAsset();
    asset.doc["nodes"][1]["children"] = {0};  // child -> parent -> child
    const std::string message = expectGltfError(writeGltf(dir, asset));
    EXPECT_CONTAINS(message, "cycle");
    EXPECT_CONTAINS(message, "parent");
}

TEST(GltfLoaderTest, NodeWithTwoParentsIsInputError) {
    TempDir dir;
    Asset asset = referenceAsset();
    asset.doc["nodes"][3]["children"] = {1};  // "child" is also a child of "parent"
    EXPECT_CONTAINS(expectGltfError(writeGltf(dir, asset)), "child");
}

TEST(GltfLoaderTest, TooDeepHierarchyIsInputError) {
    TempDir dir;
    Asset asset = referenceAsset();
    // A chain of 70 empty nodes under "cam" (node 3).
    const int first = int(asset.doc["nodes"].size());
    asset.doc["nodes"][3]["children"] = {first};
    for (int i = 0; i < 70; ++i) {
        json node = {{"name", "link" + std::to_string(i)}};
        if (i + 1 < 70) node["children"] = {first + i + 1};
        asset.doc["nodes"].push_back(node);
    }
    EXPECT_CONTAINS(expectGltfError(writeGltf(dir, asset)), "deeper than 64");
}

TEST(GltfLoaderTest, AccessorPastItsBufferIsInputError) {
    TempDir dir;
    {
        Asset asset = referenceAsset();
        asset.doc["accessors"][0]["count"] = 5;  // bufferView 0 holds 4 vec3
        EXPECT_CONTAINS(expectGltfError(writeGltf(dir, asset)), "accessor 0");
    }
    {
        Asset asset = referenceAsset();
        asset.doc["accessors"][0]["byteOffset"] = 40;
        expectGltfError(writeGltf(dir, asset));
    }
    {
        Asset asset = referenceAsset();
        asset.doc["bufferViews"][4]["byteLength"] = 4000;  // past the 180-byte buffer
        EXPECT_CONTAINS(expectGltfError(writeGltf(dir, asset)), "bufferView 4");
    }
    {
        Asset asset = referenceAsset();
        asset.doc["bufferViews"][1]["byteOffset"] = std::numeric_limits<std::uint64_t>::max() - 8;  // overflows a sum
        expectGltfError(writeGltf(dir, asset));
    }
}

TEST(GltfLoaderTest, WrongAccessorTypeIsInputError) {
    TempDir dir;
    Asset asset = referenceAsset();
    asset.doc["accessors"][0]["type"] = "VEC2";
    EXPECT_CONTAINS(expectGltfError(writeGltf(dir, asset)), "POSITION");
}

TEST(GltfLoaderTest, NanPositionIsInputErrorNamingTheMesh) {
    TempDir dir;
    Asset asset = referenceAsset();
    asset.put(kQuadPositions + 12 * 2 + 4, std::numeric_limits<float>::quiet_NaN());
    const std::string message = expectGltfError(writeGltf(dir, asset));
    EXPECT_CONTAINS(message, "'quad'");
    EXPECT_CONTAINS(message, "non-finite");
}

TEST(GltfLoaderTest, AbsurdAccessorCountIsRefusedBeforeAllocating) {
    TempDir dir;
    for (std::uint64_t count : {std::uint64_t(4'000'000'000), std::uint64_t(60'000'000)}) {
        Asset asset = referenceAsset();
        asset.doc["accessors"][0]["count"] = count;
        expectGltfError(writeGltf(dir, asset));
    }
}

TEST(GltfLoaderTest, SparseAccessorIsInputError) {
    TempDir dir;
    Asset asset = referenceAsset();
    asset.doc["accessors"][0]["sparse"] = {
        {"count", 1},
        {"indices", {{"bufferView", 5}, {"componentType", 5121}}},
        {"values", {{"bufferView", 1}}},
    };
    EXPECT_CONTAINS(expectGltfError(writeGltf(dir, asset)), "sparse");
}

TEST(GltfLoaderTest, UnsupportedRequiredExtensionIsInputError) {
    TempDir dir;
    Asset asset = referenceAsset();
    asset.doc["extensionsUsed"].push_back("KHR_draco_mesh_compression");
    asset.doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
    EXPECT_CONTAINS(expectGltfError(writeGltf(dir, asset)), "KHR_draco_mesh_compression");
}

// ---- OBJ -----------------------------------------------------------------------------------

const char* const kObj = R"(mtllib scene.mtl
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vn 0 0 1
o floor
f 1 2 5
usemtl painted
f 1/1/1 2/2/1 3/3/1 4/4/1
o mirrors
usemtl mirror_front
f 1 2 3
usemtl shiny
f 1 3 4
)";

const char* const kMtl = R"(newmtl painted
Kd 0.8 0.2 0.1
map_Kd tex.png
newmtl mirror_front
Kd 0.9 0.85 0.8
newmtl shiny
Kd 0.1 0.2 0.3
Ks 0.7 0.6 0.5
illum 3
)";

const cubetrace::Mesh* findMesh(const Scene& scene, const std::string& name) {
    for (const cubetrace::Mesh& m : scene.meshes)
        if (m.name == name) return &m;
    ADD_FAILURE() << "no mesh " << name;
    return nullptr;
}

std::size_t findVertex(const cubetrace::Mesh& mesh, const glm::vec3& p) {
    for (std::size_t i = 0; i < mesh.positions.size(); ++i)
        if (mesh.positions[i] == p) return i;
    ADD_FAILURE() << "no vertex at " << p.x << " " << p.y << " " << p.z << " in " << mesh.name;
    return 0;
}

TEST(ObjLoaderTest, LoadsGroupsMaterialsMirrorsAndFlipsV) {
    TempDir dir;
    writeFile(dir / "scene.obj", std::string(kObj));
    writeFile(dir / "scene.mtl", std::string(kMtl));
    writeFile(dir / "tex.png", pngBytes(2, 2, 4, kQuadrants));
    const Scene scene = cubetrace::loadObj(dir / "scene.obj");
    EXPECT_EQ(scene.name, "scene");

    // Materials: the MTL's, then "default" for the face before any usemtl.
    ASSERT_EQ(scene.materials.size(), 4u);
    EXPECT_FALSE(scene.materials[0].mirror);
    EXPECT_TRUE(scene.materials[1].mirror);  // by name
    expectNear(scene.materials[1].reflectance, glm::vec3(0.9f, 0.85f, 0.8f));  // Ks is zero: Kd
    EXPECT_TRUE(scene.materials[2].mirror);  // by illum 3
    expectNear(scene.materials[2].reflectance, glm::vec3(0.7f, 0.6f, 0.5f));  // Ks
    expectNear(glm::vec3(scene.materials[2].baseColor), glm::vec3(0.1f, 0.2f, 0.3f));
    EXPECT_EQ(scene.materials[3].name, "default");

    // One mesh per (shape, material).
    ASSERT_EQ(scene.meshes.size(), 4u);
    const cubetrace::Mesh* plain = findMesh(scene, "floor#default");
    const cubetrace::Mesh* painted = findMesh(scene, "floor#painted");
    ASSERT_TRUE(plain && painted && findMesh(scene, "mirrors#mirror_front") && findMesh(scene, "mirrors#shiny"));
    EXPECT_EQ(plain->material, 3);
    EXPECT_EQ(findMesh(scene, "mirrors#shiny")->material, 2);
    EXPECT_EQ(scene.mirrorCount(), 2u);

    // The quad is triangulated and its 4 corners become 4 vertices.
    EXPECT_EQ(painted->positions.size(), 4u);
    EXPECT_EQ(painted->indices.size(), 6u);
    for (const glm::vec3& n : painted->normals) expectNear(n, glm::vec3(0, 0, 1));
    // No vn: computed from the triangle (0,0,0) (1,0,0) (0,0,1), which faces -Y.
    for (const glm::vec3& n : plain->normals) expectNear(n, glm::vec3(0, -1, 0));

    // v is flipped: vt (0,0) is the image's bottom-left in OBJ, uv (0,1) in cubetrace, and
    // vt (0,1) at (0,1,0) lands on the top-left (red) texel.
    EXPECT_EQ(painted->uvs[findVertex(*painted, glm::vec3(0, 0, 0))], glm::vec2(0, 1));
    const glm::vec2 topLeft = painted->uvs[findVertex(*painted, glm::vec3(0, 1, 0))];
    EXPECT_EQ(topLeft, glm::vec2(0, 0));
    const cubetrace::Material& paintedMaterial = scene.materials.at(std::size_t(painted->material));
    ASSERT_GE(paintedMaterial.texture, 0);
    const cubetrace::Texture& t = scene.textures.at(std::size_t(paintedMaterial.texture));
    ASSERT_EQ(t.width, 2);
    ASSERT_EQ(t.height, 2);
    EXPECT_EQ(texel(t, int(topLeft.x * 2), int(topLeft.y * 2)), (std::array<std::uint8_t, 4>{255, 0, 0, 255}));
    EXPECT_EQ(texel(t, 0, 1), (std::array<std::uint8_t, 4>{0, 0, 255, 255}));

    // No camera in OBJ: the bounds are framed.
    const cubetrace::Bounds bounds = scene.worldBounds();
    expectNear(scene.camera.target, bounds.center());
    EXPECT_GT(scene.camera.position.z, bounds.max.z);
    EXPECT_NO_THROW(cubetrace::validateScene(scene));
}

TEST(ObjLoaderTest, NormalsTheFileLacksFollowItsSmoothingGroups) {
    // Two faces sharing the edge (0,0,0)-(1,0,0), facing +Z and +Y: welded within smoothing group
    // 1, flat with s off (the OBJ default when a file says nothing).
    TempDir dir;
    writeFile(dir / "roof.obj", std::string(R"(v 0 0 0
v 1 0 0
v 0 1 0
v 0 0 1
o smooth
s 1
f 1 2 3
f 1 4 2
o flat
s off
f 1 2 3
f 1 4 2
)"));
    const Scene scene = cubetrace::loadObj(dir / "roof.obj");
    const cubetrace::Mesh* smooth = findMesh(scene, "smooth");
    const cubetrace::Mesh* flat = findMesh(scene, "flat");
    ASSERT_TRUE(smooth && flat);
    EXPECT_EQ(smooth->positions.size(), 4u);
    expectNear(smooth->normals[findVertex(*smooth, glm::vec3(0, 0, 0))], glm::normalize(glm::vec3(0, 1, 1)));
    expectNear(smooth->normals[findVertex(*smooth, glm::vec3(0, 1, 0))], glm::vec3(0, 0, 1));
    ASSERT_EQ(flat->positions.size(), 6u) << "a vertex of its own for each face's corner";
    for (std::size_t k = 0; k < 6; ++k) expectNear(flat->normals[flat->indices[k]], k < 3 ? glm::vec3(0, 0, 1) : glm::vec3(0, 1, 0));
}

TEST(ObjLoaderTest, MaterialLibraryWithSpacesInItsNameLoads) {
    // tinyobj splits "mtllib my mats.mtl" into "my" and "mats.mtl"; the whole name is the file.
    TempDir dir;
    fs::create_directory(dir / "sp dir");
    writeFile(dir / "sp dir" / "quad sp.obj", std::string("mtllib my mats.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl mirror_a\nf 1 2 3\n"));
    writeFile(dir / "sp dir" / "my mats.mtl", std::string("newmtl mirror_a\nKd 0.9 0.9 0.9\n"));
    ::testing::internal::CaptureStderr();
    const Scene scene = cubetrace::loadObj(dir / "sp dir" / "quad sp.obj");
    EXPECT_EQ(::testing::internal::GetCapturedStderr().find("material library"), std::string::npos);
    ASSERT_EQ(scene.materials.size(), 1u);
    EXPECT_EQ(scene.materials[0].name, "mirror_a");
    EXPECT_EQ(scene.mirrorCount(), 1u);
}

TEST(ObjLoaderTest, MissingTextureLoadsWithFallback) {
    TempDir dir;
    writeFile(dir / "scene.obj", std::string(kObj));
    writeFile(dir / "scene.mtl", std::string(kMtl));  // tex.png is not written
    ::testing::internal::CaptureStderr();
    const Scene scene = cubetrace::loadObj(dir / "scene.obj");
    const std::string log = ::testing::internal::GetCapturedStderr();
    EXPECT_CONTAINS(log, "texture tex.png: ");
    EXPECT_CONTAINS(log, "using fallback");
    ASSERT_EQ(scene.textures.size(), 1u);
    EXPECT_EQ(scene.textures[0].rgba, cubetrace::fallbackTexture("tex.png").rgba);
}

TEST(ObjLoaderTest, MissingMtlGivesDefaultMaterial) {
    TempDir dir;
    writeFile(dir / "scene.obj", std::string(kObj));
    ::testing::internal::CaptureStderr();
    const Scene scene = cubetrace::loadObj(dir / "scene.obj");
    ::testing::internal::GetCapturedStderr();
    ASSERT_FALSE(scene.meshes.empty());
    for (const cubetrace::Mesh& mesh : scene.meshes)
        EXPECT_EQ(scene.materials.at(std::size_t(mesh.material)).name, "default");
}

TEST(ObjLoaderTest, MissingFileIsInputError) {
    TempDir dir;
    EXPECT_CONTAINS(expectObjError(dir / "absent.obj"), "no such file");
}

TEST(ObjLoaderTest, IndexOutOfRangeIsInputError) {
    TempDir dir;
    const fs::path path = dir / "bad.obj";
    ::testing::internal::CaptureStderr();  // tinyobjloader warns before the loader refuses
    writeFile(path, std::string("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"));
    EXPECT_CONTAINS(expectObjError(path), "position index 9");
    writeFile(path, std::string("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -9\n"));
    expectObjError(path);
    writeFile(path, std::string("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/4\n"));
    EXPECT_CONTAINS(expectObjError(path), "texture coordinate");
    writeFile(path, std::string("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n"));  // 0 is not an OBJ index
    expectObjError(path);
    ::testing::internal::GetCapturedStderr();
}

TEST(ObjLoaderTest, NonFiniteOrMalformedCoordinateIsInputErrorNamingTheLine) {
    // tinyobjloader reads these as 0: the vertex would move to the origin without a word.
    TempDir dir;
    const fs::path path = dir / "bad.obj";
    const std::pair<std::string, std::string> cases[] = {
        {"v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n", "line 2: v 'nan' is not a finite"},
        {"v 0 0 0\n# a comment\nv 1 0 0\nv 0 1 -inf\nf 1 2 3\n", "line 4: v '-inf' is not a finite"},
        {"v 1e400 0 0\nv 1 0 0\nv 0 1 0\no spike\nf 1 2 3\n", "line 1: v '1e400' is not a finite"},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1e39\nf 1//1 2//1 3//1\n", "line 4: vn '1e39' is not a finite 32-bit"},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0.5 abc\nf 1/1 2/1 3/1\n", "line 4: vt 'abc' is not a number"},
        {"v 0 0 0\nv 1 0x10 0\nv 0 1 0\nf 1 2 3\n", "line 2: v '0x10' is not a number"},
    };
    for (const auto& [text, expected] : cases) {
        writeFile(path, text);
        const std::string message = expectObjError(path);
        EXPECT_CONTAINS(message, expected);
        EXPECT_CONTAINS(message, path.string());
    }
    // What OBJ writers emit stays accepted: signs, exponents, a w, vertex colours, a trailing comment.
    writeFile(path, std::string("v +0 -0.0 .5e-3 1\nv 1 0 0 0.2 0.3 0.4\nv 0 1 0 # apex\n\tvn 0 0 1\nf 1//1 2//1 3//1\n"));
    EXPECT_NO_THROW(cubetrace::loadScene(path.string()));
}

TEST(ObjLoaderTest, FileWithoutFacesIsInputError) {
    TempDir dir;
    writeFile(dir / "empty.obj", std::string("v 0 0 0\n"));
    EXPECT_CONTAINS(expectObjError(dir / "empty.obj"), "no faces");
}

// ---- shared helpers ------------------------------------------------------------------------

TEST(LoaderUtilTest, SmoothNormalsAreAreaWeightedAndWelded) {
    // Vertex 0 is shared by a big triangle facing +Z and a small one facing +X: the sum of the
    // unnormalised face normals, (a, 0, b) with a = 2*area_x, b = 2*area_z, gives the weighting.
    cubetrace::Mesh mesh;
    mesh.positions = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0, 1, 0}, {0, 0, 1}};
    mesh.indices = {0, 1, 2, 0, 3, 4};
    cubetrace::loader::computeSmoothNormals(mesh);
    expectNear(mesh.normals[0], glm::normalize(glm::vec3(1, 0, 4)));
    expectNear(mesh.normals[1], glm::vec3(0, 0, 1));
    expectNear(mesh.normals[4], glm::vec3(1, 0, 0));

    // Given normals are kept (normalised); welded vertices share one normal.
    cubetrace::Mesh split;
    split.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    split.normals = {glm::vec3(0), glm::vec3(0, 0, 3), glm::vec3(0), glm::vec3(0), glm::vec3(0), glm::vec3(0)};
    split.indices = {0, 1, 2, 3, 4, 5};
    const std::vector<std::uint32_t> weld = {0, 1, 2, 0, 2, 3};
    cubetrace::loader::computeSmoothNormals(split, weld);
    expectNear(split.normals[1], glm::vec3(0, 0, 1));
    expectNear(split.normals[0], split.normals[3]);
    expectNear(split.normals[0], glm::normalize(glm::vec3(1, 0, 1)));
}

TEST(LoaderUtilTest, FrameBoundsFitsTheBoundingSphere) {
    cubetrace::Bounds bounds;
    bounds.extend(glm::vec3(-1, -2, -3));
    bounds.extend(glm::vec3(3, 2, 1));
    const cubetrace::Camera camera = cubetrace::loader::frameBounds(bounds);
    expectNear(camera.target, glm::vec3(1, 0, -1));
    const float radius = 0.5f * glm::length(bounds.extent());
    const float distance = glm::length(camera.position - camera.target);
    // The sphere fits the vertical field of view when sin(fov / 2) * distance >= radius.
    EXPECT_GE(std::sin(glm::radians(camera.fovYDegrees) * 0.5f) * distance, radius);
    EXPECT_GT(camera.position.z, bounds.max.z);
    EXPECT_GT(camera.position.y, camera.target.y);
}

TEST(LoaderUtilTest, StartsWithAnyCase) {
    using cubetrace::loader::startsWithAnyCase;
    EXPECT_TRUE(startsWithAnyCase("Probe.001", "probe"));
    EXPECT_TRUE(startsWithAnyCase("MIRROR_glass", "mirror"));
    EXPECT_TRUE(startsWithAnyCase("probe", "probe"));
    EXPECT_FALSE(startsWithAnyCase("prob", "probe"));
    EXPECT_FALSE(startsWithAnyCase("my probe", "probe"));
}

TEST(LoaderUtilTest, OneLineJoinsLines) {
    EXPECT_EQ(cubetrace::loader::oneLine("a\n\n  b  \r\nc\n"), "a; b; c");
    EXPECT_EQ(cubetrace::loader::oneLine(""), "");
}

}  // namespace
