// Wavefront OBJ + MTL loader on tinyobjloader. OBJ indexes positions, normals and texture
// coordinates separately per face corner; the GPU wants one index per vertex, so each distinct
// (v, vn, vt) triple becomes one vertex. tinyobjloader does not range-check indices: done here.
#include <charconv>
#include <cmath>
#include <cstddef>
#include <limits>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <tiny_obj_loader.h>

#include <cubetrace/error.h>
#include <cubetrace/scene.h>

#include "scene/loader_util.h"

namespace cubetrace {

namespace {

struct Corner {
    int v, vn, vt;
    // Without vn, what its normal is welded over: the face's smoothing group (> 0: shared with
    // the group's faces at this position), or -(face + 1) in no group (s off or none: flat).
    // 0 with vn: the file's normal.
    long long smooth;
    bool operator==(const Corner&) const = default;
};

struct CornerHash {
    std::size_t operator()(const Corner& c) const noexcept {
        // Boost-style hash_combine: cheap, and good enough for index triples.
        std::size_t h = std::hash<int>{}(c.v);
        h ^= std::hash<int>{}(c.vn) + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
        h ^= std::hash<int>{}(c.vt) + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
        h ^= std::hash<long long>{}(c.smooth) + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
        return h;
    }
};

/// The faces of one shape that share a material, while they are being de-indexed.
struct Group {
    int objMaterial = -1;
    Mesh mesh;
    std::unordered_map<Corner, std::uint32_t, CornerHash> vertexOf;
    std::vector<std::pair<int, long long>> weldKey;  ///< (OBJ v index, Corner::smooth) per vertex, for smooth normals
};

/// Hands tinyobj the MTL files an OBJ names, through an MtlSource instead of tinyobj's own
/// file reader, which opens any path (a FIFO, /dev/zero) and splits folder names at ':'.
class MtlReader : public tinyobj::MaterialReader {
public:
    /// `libraries`: the rest of each mtllib line, whole (tinyobj splits it at spaces).
    MtlReader(const loader::MtlSource& source, std::vector<std::string> libraries)
        : source_(source), libraries_(std::move(libraries)) {}

    bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials,
                    std::map<std::string, int>* materialMap, std::string* warn, std::string* err) override {
        std::string why;
        std::unique_ptr<std::istream> in = source_ ? source_(name, why) : nullptr;
        if (!in) {
            // A file name with spaces ("mtllib my mats.mtl"), which tinyobj took for two: the
            // whole line, if this name is one of its words and it names a file.
            for (const std::string& whole : libraries_) {
                if (whole == name || !hasWord(whole, name) || !source_) continue;
                std::string whyWhole;
                if (std::unique_ptr<std::istream> file = source_(whole, whyWhole)) {
                    tinyobj::LoadMtl(materialMap, materials, file.get(), warn, err);
                    return true;
                }
            }
            if (warn) *warn += "material library " + name + ": " + (why.empty() ? "not found" : why) + "\n";
            return false;
        }
        tinyobj::LoadMtl(materialMap, materials, in.get(), warn, err);
        return true;
    }

private:
    static bool hasWord(const std::string& text, const std::string& word) {
        std::istringstream words(text);
        for (std::string w; words >> w;)
            if (w == word) return true;
        return false;
    }

    const loader::MtlSource& source_;
    std::vector<std::string> libraries_;
};

/// Why token `s` of a v, vn or vt line is no coordinate ("" when it is one): tinyobjloader reads
/// "nan", "inf" and anything it cannot parse as 0 without a word, which would silently move a
/// vertex to the origin.
std::string badCoordinate(std::string_view s) {
    std::string_view digits = s;
    if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);  // from_chars takes no '+'
    double value = 0.0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    const bool whole = ec == std::errc() && end == digits.data() + digits.size();
    const char* problem = nullptr;
    if (ec == std::errc::result_out_of_range || (whole && !(std::isfinite(value) && std::abs(value) <= std::numeric_limits<float>::max())))
        problem = "' is not a finite 32-bit number";
    else if (!whole)
        problem = "' is not a number";
    if (!problem) return "";
    // Appended piece by piece (GCC 12's -Wrestrict misreads a chain of + on a temporary).
    std::string why = "'";
    why.append(s);
    why.append(problem);
    return why;
}

/// Checks every coordinate of the v, vn and vt lines, naming the first bad one by its line, and
/// rewinds the stream for tinyobjloader. Returns the rest of each mtllib line, trimmed.
std::vector<std::string> checkCoordinates(std::istream& obj, const std::filesystem::path& path) {
    std::vector<std::string> libraries;
    std::string line;
    for (std::size_t number = 1; std::getline(obj, line); ++number) {
        std::size_t i = line.find_first_not_of(" \t");
        if (i != std::string::npos && line.compare(i, 6, "mtllib") == 0 && i + 6 < line.size() && (line[i + 6] == ' ' || line[i + 6] == '\t')) {
            const std::size_t first = line.find_first_not_of(" \t", i + 6);
            const std::size_t last = line.find_last_not_of(" \t\r");
            if (first != std::string::npos && last != std::string::npos && last >= first) libraries.push_back(line.substr(first, last - first + 1));
            continue;
        }
        if (i == std::string::npos || line[i] != 'v') continue;
        const std::size_t keyEnd = line.find_first_of(" \t\r", i);
        const std::string_view key = std::string_view(line).substr(i, keyEnd == std::string::npos ? std::string::npos : keyEnd - i);
        if (key != "v" && key != "vn" && key != "vt") continue;
        for (i = keyEnd; i != std::string::npos && i < line.size();) {
            i = line.find_first_not_of(" \t\r", i);
            if (i == std::string::npos || line[i] == '#') break;  // a trailing comment
            const std::size_t end = std::min(line.find_first_of(" \t\r", i), line.size());
            if (const std::string why = badCoordinate(std::string_view(line).substr(i, end - i)); !why.empty()) {
                std::string message = path.string();
                message.append(": line ").append(std::to_string(number)).append(": ").append(key).append(" ").append(why);
                throw Error(ErrorKind::Input, message);
            }
            i = end;
        }
    }
    obj.clear();
    obj.seekg(0);
    return libraries;
}

class ObjSceneReader {
public:
    explicit ObjSceneReader(const std::filesystem::path& path) : path_(path) {}

    Scene read(std::istream& obj, const loader::MtlSource& mtl);

private:
    [[noreturn]] void fail(const std::string& problem) const {
        throw Error(ErrorKind::Input, path_.string() + ": " + problem);
    }

    void readMaterials(const std::vector<tinyobj::material_t>& materials);
    int texture(const std::string& texname);
    int defaultMaterial();
    void readShape(const tinyobj::attrib_t& attrib, const tinyobj::shape_t& shape, std::size_t shapeIndex,
                   std::size_t materialCount);

    std::filesystem::path path_;
    Scene scene_;
    std::map<std::string, int> textureOf_;  ///< Scene::textures index per map_Kd name
    int defaultMaterial_ = -1;
};

int ObjSceneReader::defaultMaterial() {
    if (defaultMaterial_ < 0) {
        scene_.materials.push_back(loader::defaultMaterial());
        defaultMaterial_ = int(scene_.materials.size()) - 1;
    }
    return defaultMaterial_;
}

int ObjSceneReader::texture(const std::string& texname) {
    if (const auto it = textureOf_.find(texname); it != textureOf_.end()) return it->second;
    // MTL paths are relative to the OBJ's folder (tinyobjloader looked for the MTL there too).
    scene_.textures.push_back(loader::loadTextureFile(path_.parent_path() / texname, texname, path_));
    const int index = int(scene_.textures.size()) - 1;
    textureOf_.emplace(texname, index);
    return index;
}

void ObjSceneReader::readMaterials(const std::vector<tinyobj::material_t>& materials) {
    // One cubetrace material per MTL material, same order, so tinyobj's material ids index both.
    for (std::size_t i = 0; i < materials.size(); ++i) {
        const tinyobj::material_t& om = materials[i];
        Material m;
        m.name = om.name.empty() ? "material" + std::to_string(i) : om.name;
        const glm::vec3 kd(om.diffuse[0], om.diffuse[1], om.diffuse[2]);
        const glm::vec3 ks(om.specular[0], om.specular[1], om.specular[2]);
        m.baseColor = glm::vec4(kd, 1.0f);  // cubetrace draws opaque surfaces; "d" is ignored
        if (!om.diffuse_texname.empty()) m.texture = texture(om.diffuse_texname);
        // illum 3 is MTL's "reflection on, ray trace on"; a name prefix lets any tool mark one.
        m.mirror = loader::startsWithAnyCase(m.name, "mirror") || om.illum == 3;
        if (m.mirror) m.reflectance = ks != glm::vec3(0.0f) ? ks : kd;
        scene_.materials.push_back(std::move(m));
    }
}

void ObjSceneReader::readShape(const tinyobj::attrib_t& attrib, const tinyobj::shape_t& shape, std::size_t shapeIndex,
                          std::size_t materialCount) {
    const std::string shapeName = shape.name.empty() ? "shape" + std::to_string(shapeIndex) : shape.name;
    const std::string where = "shape '" + shapeName + "'";
    const tinyobj::mesh_t& om = shape.mesh;
    const std::size_t positionCount = attrib.vertices.size() / 3;
    const std::size_t normalCount = attrib.normals.size() / 3;
    const std::size_t texcoordCount = attrib.texcoords.size() / 2;
    if (om.indices.size() > loader::kMaxElements)
        fail(where + ": " + std::to_string(om.indices.size()) + " face corners exceed the limit of " +
             std::to_string(loader::kMaxElements));

    std::vector<Group> groups;
    std::map<int, std::size_t> groupOf;  // material id -> groups index, in order of first use
    std::size_t corner = 0;
    for (std::size_t f = 0; f < om.num_face_vertices.size(); ++f) {
        const std::string face = where + ": face " + std::to_string(f + 1);
        const unsigned faceVertices = om.num_face_vertices[f];
        // triangulate = true leaves only triangles; anything else is a face tinyobj could not split.
        if (faceVertices != 3) fail(face + " has " + std::to_string(faceVertices) + " vertices after triangulation");
        if (corner + 3 > om.indices.size()) fail(face + " refers past the end of the index list");
        const int materialId = f < om.material_ids.size() ? om.material_ids[f] : -1;
        if (materialId < -1 || materialId >= int(materialCount))
            fail(face + ": material id " + std::to_string(materialId) + " is out of range (" +
                 std::to_string(materialCount) + " materials)");

        auto [slot, inserted] = groupOf.try_emplace(materialId, groups.size());
        if (inserted) {
            groups.emplace_back();
            groups.back().objMaterial = materialId;
        }
        Group& group = groups[slot->second];

        for (int k = 0; k < 3; ++k, ++corner) {
            const tinyobj::index_t& idx = om.indices[corner];
            // tinyobj has made indices 0-based and resolved negative (relative) ones; -1 marks
            // an absent vn or vt. It warns about, but keeps, indices past the end or before the
            // start, so each one is checked here (reported 1-based, as in the file).
            const auto check = [&](int index, std::size_t count, bool optional, const char* what) {
                if ((optional && index == -1) || (index >= 0 && std::size_t(index) < count)) return;
                fail(face + ": " + what + " index " + std::to_string(index + 1) + " is out of range (" +
                     std::to_string(count) + " in the file)");
            };
            check(idx.vertex_index, positionCount, false, "position");
            check(idx.normal_index, normalCount, true, "normal");
            check(idx.texcoord_index, texcoordCount, true, "texture coordinate");

            const unsigned smoothingGroup = f < om.smoothing_group_ids.size() ? om.smoothing_group_ids[f] : 0u;
            const long long smooth = idx.normal_index >= 0 ? 0 : smoothingGroup != 0 ? (long long)smoothingGroup : -(long long)(f + 1);
            const Corner key{idx.vertex_index, idx.normal_index, idx.texcoord_index, smooth};
            auto [it, isNew] = group.vertexOf.try_emplace(key, std::uint32_t(group.mesh.positions.size()));
            if (isNew) {
                const std::size_t v = std::size_t(key.v);
                group.mesh.positions.emplace_back(attrib.vertices[3 * v], attrib.vertices[3 * v + 1],
                                                  attrib.vertices[3 * v + 2]);
                glm::vec3 normal(0.0f);  // zero = absent, filled by computeSmoothNormals
                if (key.vn >= 0) {
                    const std::size_t n = std::size_t(key.vn);
                    normal = glm::vec3(attrib.normals[3 * n], attrib.normals[3 * n + 1], attrib.normals[3 * n + 2]);
                }
                group.mesh.normals.push_back(normal);
                glm::vec2 uv(0.0f);
                if (key.vt >= 0) {
                    const std::size_t t = std::size_t(key.vt);
                    // OBJ puts v = 0 at the image's bottom row, cubetrace at the top: flip.
                    uv = glm::vec2(attrib.texcoords[2 * t], 1.0f - attrib.texcoords[2 * t + 1]);
                }
                group.mesh.uvs.push_back(uv);
                group.weldKey.emplace_back(key.v, key.smooth);
            }
            group.mesh.indices.push_back(it->second);
        }
    }

    for (Group& group : groups) {
        Mesh& mesh = group.mesh;
        mesh.material = group.objMaterial >= 0 ? group.objMaterial : defaultMaterial();
        mesh.name = shapeName;
        if (groups.size() > 1) mesh.name += "#" + scene_.materials[std::size_t(mesh.material)].name;
        loader::checkFinite(mesh, path_);
        // Normals the file does not give: welded by OBJ position index within a smoothing group,
        // so that vertices split only by their uv share a smooth normal; a face in no group
        // (s off, or no s at all: the OBJ default) is flat. Dense weld ids for the helper.
        std::map<std::pair<int, long long>, std::uint32_t> dense;
        std::vector<std::uint32_t> weldIds;
        weldIds.reserve(group.weldKey.size());
        for (const auto& key : group.weldKey) weldIds.push_back(dense.try_emplace(key, std::uint32_t(dense.size())).first->second);
        loader::computeSmoothNormals(mesh, weldIds);
        scene_.meshes.push_back(std::move(mesh));
    }
}

Scene ObjSceneReader::read(std::istream& obj, const loader::MtlSource& mtl) {
    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
    std::string warnings, errors;
    MtlReader mtlReader(mtl, checkCoordinates(obj, path_));
    // Triangulated by tinyobj; no vertex colours (cubetrace has no use for them).
    const bool ok = tinyobj::LoadObj(&attrib, &shapes, &materials, &warnings, &errors, &obj, &mtlReader,
                                     /*triangulate=*/true, /*default_vcols_fallback=*/false);
    if (!ok) fail(errors.empty() ? "cannot parse OBJ" : loader::oneLine(errors));
    if (!warnings.empty()) loader::warn(path_, loader::oneLine(warnings));
    if (!errors.empty()) loader::warn(path_, loader::oneLine(errors));

    // Each face corner becomes one index and at most one vertex: check the whole scene's size
    // before building any of it.
    std::size_t corners = 0;
    for (const tinyobj::shape_t& shape : shapes) corners += shape.mesh.indices.size();
    if (corners > loader::kMaxSceneElements / 2)
        fail(std::to_string(corners) + " face corners exceed the limit of " +
             std::to_string(loader::kMaxSceneElements / 2) + " for a scene");

    scene_.name = path_.stem().string();
    readMaterials(materials);
    for (std::size_t s = 0; s < shapes.size(); ++s) readShape(attrib, shapes[s], s, materials.size());
    if (scene_.meshes.empty()) fail("contains no faces");
    scene_.camera = loader::frameBounds(scene_.worldBounds());
    return std::move(scene_);
}

}  // namespace

namespace loader {

Scene parseObj(std::istream& obj, const MtlSource& mtl, const std::filesystem::path& path) {
    return ObjSceneReader(path).read(obj, mtl);
}

}  // namespace loader

Scene loadObj(const std::filesystem::path& path) {
    const auto fail = [&](const std::string& problem) { throw Error(ErrorKind::Input, path.string() + ": " + problem); };
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) fail("no such file");
    if (!std::filesystem::is_regular_file(path, ec)) fail("not a regular file");
    if (const std::uintmax_t size = std::filesystem::file_size(path, ec); !ec && size > loader::kMaxFileBytes)
        fail(std::to_string(size) + " bytes exceed the limit of " + std::to_string(loader::kMaxFileBytes));
    std::ifstream in(path, std::ios::binary);
    if (!in) fail("cannot open");

    // MTL paths are relative to the OBJ's folder; the same checks as for any file a scene reads.
    const std::filesystem::path folder = path.parent_path();
    const loader::MtlSource mtl = [&](const std::string& name, std::string& why) -> std::unique_ptr<std::istream> {
        const std::filesystem::path file = folder / name;
        std::error_code fileEc;
        if (!std::filesystem::is_regular_file(file, fileEc)) {
            why = "cannot open " + file.string();
            return nullptr;
        }
        if (std::filesystem::file_size(file, fileEc) > loader::kMaxFileBytes) {
            why = file.string() + " is larger than " + std::to_string(loader::kMaxFileBytes) + " bytes";
            return nullptr;
        }
        auto stream = std::make_unique<std::ifstream>(file, std::ios::binary);
        if (!*stream) {
            why = "cannot open " + file.string();
            return nullptr;
        }
        return stream;
    };
    return loader::parseObj(in, mtl, path);
}

}  // namespace cubetrace
