// Shared loader helpers: see loader_util.h.
#include "scene/loader_util.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <fstream>
#include <iostream>
#include <optional>
#include <vector>

#include <stb/stb_image.h>

#include <cubetrace/error.h>

#include "util/finite.h"

namespace cubetrace::loader {

void warn(const std::filesystem::path& path, std::string_view message) {
    std::cerr << "warning: " << path.string() << ": " << message << "\n";
}

std::string lowerExtension(const std::filesystem::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

bool startsWithAnyCase(std::string_view text, std::string_view lowerPrefix) {
    if (text.size() < lowerPrefix.size()) return false;
    for (std::size_t i = 0; i < lowerPrefix.size(); ++i)
        if (std::tolower(static_cast<unsigned char>(text[i])) != lowerPrefix[i]) return false;
    return true;
}

std::string oneLine(std::string_view text) {
    std::string out;
    std::size_t start = 0;
    while (start <= text.size()) {
        std::size_t end = text.find_first_of("\r\n", start);
        if (end == std::string_view::npos) end = text.size();
        std::string_view line = text.substr(start, end - start);
        const std::size_t first = line.find_first_not_of(" \t");
        if (first != std::string_view::npos) {
            line = line.substr(first, line.find_last_not_of(" \t") - first + 1);
            if (!out.empty()) out += "; ";
            out += line;
        }
        start = end + 1;
    }
    return out;
}

Material defaultMaterial() {
    Material m;
    m.name = "default";
    m.baseColor = glm::vec4(0.5f, 0.5f, 0.5f, 1.0f);
    return m;
}

void computeSmoothNormals(Mesh& mesh, std::span<const std::uint32_t> weldIds) {
    const std::size_t n = mesh.positions.size();
    mesh.normals.resize(n, glm::vec3(0.0f));
    CT_DCHECK(weldIds.empty() || weldIds.size() == n);

    const auto missing = [&](std::size_t i) { return !(glm::dot(mesh.normals[i], mesh.normals[i]) > 0.0f); };
    bool anyMissing = false;
    for (std::size_t i = 0; i < n; ++i) anyMissing = anyMissing || missing(i);

    if (anyMissing) {
        std::size_t groups = n;
        if (!weldIds.empty()) groups = std::size_t(*std::max_element(weldIds.begin(), weldIds.end())) + 1;
        const auto group = [&](std::uint32_t v) { return weldIds.empty() ? std::size_t(v) : std::size_t(weldIds[v]); };
        // The unnormalised cross product has length twice the triangle's area, so summing it
        // weights each face by its area (the common choice; cf. Max 1999 for alternatives).
        std::vector<glm::vec3> sum(groups, glm::vec3(0.0f));
        for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
            const std::uint32_t a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
            CT_DCHECK(a < n && b < n && c < n);
            const glm::vec3 face =
                glm::cross(mesh.positions[b] - mesh.positions[a], mesh.positions[c] - mesh.positions[a]);
            sum[group(a)] += face;
            sum[group(b)] += face;
            sum[group(c)] += face;
        }
        for (std::size_t i = 0; i < n; ++i) {
            if (!missing(i)) continue;
            const glm::vec3 s = sum[group(std::uint32_t(i))];
            // A vertex on degenerate triangles only has no direction; any unit vector keeps the
            // "unit length" invariant, and such a vertex covers no pixels anyway.
            mesh.normals[i] = glm::dot(s, s) > 0.0f ? s : glm::vec3(0.0f, 1.0f, 0.0f);
        }
    }
    for (glm::vec3& normal : mesh.normals) normal = glm::normalize(normal);
}

void checkFinite(const Mesh& mesh, const std::filesystem::path& path) {
    const auto fail = [&](const char* what, std::size_t i) {
        throw Error(ErrorKind::Input, path.string() + ": mesh '" + mesh.name + "': non-finite " + what +
                                          " at vertex " + std::to_string(i));
    };
    for (std::size_t i = 0; i < mesh.positions.size(); ++i)
        if (!finite(mesh.positions[i])) fail("position", i);
    for (std::size_t i = 0; i < mesh.normals.size(); ++i)
        if (!finite(mesh.normals[i])) fail("normal", i);
    for (std::size_t i = 0; i < mesh.uvs.size(); ++i)
        if (!finite(mesh.uvs[i])) fail("texture coordinate", i);
}

Texture fallbackWithWarning(const std::string& name, std::string_view why, const std::filesystem::path& path) {
    warn(path, "texture " + name + ": " + std::string(why) + "; using fallback");
    return fallbackTexture(name);
}

Texture decodeTexture(std::span<const std::uint8_t> encoded, const std::string& name,
                      const std::filesystem::path& path) {
    if (encoded.empty()) return fallbackWithWarning(name, "no image data", path);
    if (encoded.size() > std::size_t(INT_MAX)) return fallbackWithWarning(name, "image larger than 2 GiB", path);
    const int size = int(encoded.size());

    // Read the header first so an absurd size is refused before stb allocates for it.
    int width = 0, height = 0, channels = 0;
    if (!stbi_info_from_memory(encoded.data(), size, &width, &height, &channels))
        return fallbackWithWarning(name, std::string("cannot decode image: ") + stbi_failure_reason(), path);
    if (width < 1 || height < 1 || width > kMaxTextureSide || height > kMaxTextureSide)
        return fallbackWithWarning(name,
                                   "image is " + std::to_string(width) + "x" + std::to_string(height) +
                                       ", sides must be 1 to " + std::to_string(kMaxTextureSide),
                                   path);

    // Asking for 4 channels makes stb expand grey, grey+alpha and RGB, and reduce 16-bit
    // PNGs to 8 bits, so every texture reaches the GPU as RGBA8.
    stbi_uc* pixels = stbi_load_from_memory(encoded.data(), size, &width, &height, &channels, 4);
    if (pixels == nullptr)
        return fallbackWithWarning(name, std::string("cannot decode image: ") + stbi_failure_reason(), path);
    Texture texture;
    texture.name = name;
    texture.width = width;
    texture.height = height;
    texture.rgba.assign(pixels, pixels + std::size_t(width) * std::size_t(height) * 4);
    stbi_image_free(pixels);
    return texture;
}

Texture loadTextureFile(const std::filesystem::path& file, const std::string& name,
                        const std::filesystem::path& path) {
    std::string why;
    const std::optional<std::vector<std::uint8_t>> bytes = readRegularFile(file, why);
    if (!bytes) return fallbackWithWarning(name, why, path);
    return decodeTexture(*bytes, name, path);
}

std::optional<std::vector<std::uint8_t>> readRegularFile(const std::filesystem::path& file, std::string& why) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec)) {
        why = std::filesystem::exists(file, ec) ? "cannot read " + file.string() + ": not a regular file"
                                                : "cannot open " + file.string();
        return std::nullopt;
    }
    const std::uintmax_t size = std::filesystem::file_size(file, ec);
    if (ec) {
        why = "cannot read " + file.string() + ": " + ec.message();
        return std::nullopt;
    }
    if (size > kMaxFileBytes) {
        why = file.string() + " has " + std::to_string(size) + " bytes, more than the limit of " +
              std::to_string(kMaxFileBytes);
        return std::nullopt;
    }
    std::ifstream in(file, std::ios::binary);
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
    // Read what the size promised and no more: a file that grows meanwhile cannot push past the limit.
    in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size));
    if (!in || std::uintmax_t(in.gcount()) != size) {
        why = "cannot read " + file.string();
        return std::nullopt;
    }
    return bytes;
}

void checkJsonDepth(std::string_view json, const std::filesystem::path& path) {
    int depth = 0;
    bool inString = false;
    for (std::size_t i = 0; i < json.size(); ++i) {
        const char c = json[i];
        if (inString) {
            if (c == '\\')
                ++i;  // skip the escaped character, which may be a quote
            else if (c == '"')
                inString = false;
        } else if (c == '"') {
            inString = true;
        } else if (c == '[' || c == '{') {
            if (++depth > kMaxJsonDepth)
                throw Error(ErrorKind::Input, path.string() + ": JSON nested deeper than " +
                                                  std::to_string(kMaxJsonDepth) + " levels (at byte " +
                                                  std::to_string(i) + ")");
        } else if (c == ']' || c == '}') {
            --depth;  // unbalanced brackets are the JSON parser's to report
        }
    }
}

Camera frameBounds(const Bounds& bounds) {
    Camera camera;
    if (bounds.empty()) return camera;
    // Look at the centre from the front (+Z, glTF's and OBJ's usual "front") and slightly
    // above (direction (0, 0.3, 1)), at the distance where the bounding sphere just fits the
    // vertical field of view (r / sin(fov/2)), plus 10 % margin.
    float radius = 0.5f * glm::length(bounds.extent());
    if (!(radius > 0.0f)) radius = 1.0f;  // a single point: any distance shows it
    const float halfFov = glm::radians(camera.fovYDegrees) * 0.5f;
    const float distance = 1.1f * radius / std::sin(halfFov);
    camera.target = bounds.center();
    camera.position = camera.target + glm::normalize(glm::vec3(0.0f, 0.3f, 1.0f)) * distance;
    camera.up = glm::vec3(0.0f, 1.0f, 0.0f);
    return camera;
}

}  // namespace cubetrace::loader
