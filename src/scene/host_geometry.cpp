#include <cubetrace/host_geometry.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include <cubetrace/error.h>

#include "gl/gl.h"
#include "scene/loader_util.h"
#include "util/finite.h"

namespace cubetrace {

namespace {

// The bytes [offset, offset + size) of buffer `name`, checked against its size.
std::vector<std::uint8_t> readBack(unsigned name, std::size_t offset, std::size_t size, const char* what) {
    CT_CHECK_AS(ErrorKind::Usage, name != 0 && glIsBuffer(name)) << "HostMeshBuffers::" << what << ": not a buffer";
    GLint64 bytes = 0;
    glGetNamedBufferParameteri64v(name, GL_BUFFER_SIZE, &bytes);
    CT_CHECK_AS(ErrorKind::Usage, offset <= std::size_t(bytes) && size <= std::size_t(bytes) - offset)
        << "HostMeshBuffers::" << what << ": bytes " << offset << " to " << offset + size << " of a " << bytes << "-byte buffer";
    std::vector<std::uint8_t> data(size);
    if (size > 0) glGetNamedBufferSubData(name, GLintptr(offset), GLsizeiptr(size), data.data());
    return data;
}

template <typename T>
T load(const std::vector<std::uint8_t>& data, std::size_t at) {
    T v;
    std::memcpy(&v, data.data() + at, sizeof v);
    return v;
}

}  // namespace

Mesh meshFromHostBuffers(const HostMeshBuffers& b, std::string name, int material, const glm::mat4& worldFromObject) {
    const std::size_t stride = b.stride == 0 ? 3 * sizeof(float) : b.stride;
    const auto fits = [&](std::size_t offset, std::size_t size) { return offset <= stride && size <= stride - offset; };
    const auto fitsOptional = [&](std::ptrdiff_t offset, std::size_t size) { return offset < 0 || fits(std::size_t(offset), size); };
    // positionOffset is unsigned: a huge one must not pass as "none" (it read before the data).
    CT_CHECK_AS(ErrorKind::Usage, fits(b.positionOffset, 3 * sizeof(float)) && fitsOptional(b.normalOffset, 3 * sizeof(float)) &&
                                      fitsOptional(b.uvOffset, 2 * sizeof(float)))
        << "HostMeshBuffers: a position, normal or uv does not fit in a " << stride << "-byte vertex";
    CT_CHECK_AS(ErrorKind::Usage, b.indexCount % 3 == 0) << "HostMeshBuffers::indexCount " << b.indexCount << " is not a multiple of 3";
    // The loaders' limit, which also keeps the byte counts below from overflowing.
    CT_CHECK_AS(ErrorKind::Usage, b.vertexCount <= loader::kMaxElements && b.indexCount <= loader::kMaxElements)
        << "HostMeshBuffers: " << b.vertexCount << " vertices and " << b.indexCount << " indices, at most " << loader::kMaxElements << " each";
    CT_CHECK_AS(ErrorKind::Usage, b.vertexCount <= 1 || b.vertexCount - 1 <= (std::numeric_limits<std::size_t>::max() - stride) / stride)
        << "HostMeshBuffers: " << b.vertexCount << " vertices of " << stride << " bytes exceed the address space";
    // The last vertex need only hold its own attributes, not a whole stride.
    std::size_t lastEnd = b.positionOffset + 3 * sizeof(float);
    if (b.normalOffset >= 0) lastEnd = std::max(lastEnd, std::size_t(b.normalOffset) + 3 * sizeof(float));
    if (b.uvOffset >= 0) lastEnd = std::max(lastEnd, std::size_t(b.uvOffset) + 2 * sizeof(float));
    const std::size_t vertexBytes = b.vertexCount == 0 ? 0 : (b.vertexCount - 1) * stride + lastEnd;
    const std::vector<std::uint8_t> vertices = readBack(b.vertexBuffer, b.vertexOffset, vertexBytes, "vertexBuffer");
    const std::size_t indexSize = b.indices16 ? 2 : 4;
    const std::vector<std::uint8_t> indices = readBack(b.indexBuffer, b.indexOffset, b.indexCount * indexSize, "indexBuffer");

    Mesh mesh;
    mesh.name = std::move(name);
    mesh.material = material;
    mesh.worldFromObject = worldFromObject;
    mesh.positions.resize(b.vertexCount);
    mesh.normals.assign(b.vertexCount, glm::vec3(0.0f));
    mesh.uvs.assign(b.vertexCount, glm::vec2(0.0f));
    for (std::size_t i = 0; i < b.vertexCount; ++i) {
        const std::size_t base = i * stride;
        mesh.positions[i] = load<glm::vec3>(vertices, base + b.positionOffset);
        if (b.normalOffset >= 0) mesh.normals[i] = load<glm::vec3>(vertices, base + std::size_t(b.normalOffset));
        if (b.uvOffset >= 0) mesh.uvs[i] = load<glm::vec2>(vertices, base + std::size_t(b.uvOffset));
        CT_CHECK_AS(ErrorKind::Input, finite(mesh.positions[i]) && finite(mesh.normals[i]) && finite(mesh.uvs[i]))
            << "host mesh '" << mesh.name << "': a non-finite coordinate at vertex " << i;
    }
    mesh.indices.resize(b.indexCount);
    for (std::size_t i = 0; i < b.indexCount; ++i) {
        const std::uint32_t index = b.indices16 ? std::uint32_t(load<std::uint16_t>(indices, 2 * i)) : load<std::uint32_t>(indices, 4 * i);
        CT_CHECK_AS(ErrorKind::Input, index < b.vertexCount)
            << "host mesh '" << mesh.name << "': index " << i << " is " << index << ", past its " << b.vertexCount << " vertices";
        mesh.indices[i] = index;
    }
    loader::computeSmoothNormals(mesh);  // where the host gave none (zero length), and unit length everywhere
    return mesh;
}

}  // namespace cubetrace
