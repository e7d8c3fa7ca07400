// Geometry a host already has on the GPU, taken into a cubetrace::Scene (docs/embedding.md,
// "The host's geometry"). cubetrace builds its BVHs (the exact self-test and fallback) on the
// CPU, so it reads the host's buffers back once, when the mesh is made: a host that moves a
// mesh sets Mesh::worldFromObject and calls Renderer::meshesChanged, one that rewrites the
// vertices makes the mesh again.
#pragma once

#include <cstddef>
#include <string>

#include <glm/glm.hpp>

#include <cubetrace/scene.h>

namespace cubetrace {

/// An indexed triangle list in GL buffer objects of the current context (4.5: read with
/// glGetNamedBufferSubData, any usage flags but a buffer mapped without GL_MAP_PERSISTENT_BIT).
struct HostMeshBuffers {
    unsigned vertexBuffer = 0;       ///< GL buffer name holding the vertices
    std::size_t vertexCount = 0;
    std::size_t vertexOffset = 0;    ///< bytes from the buffer's start to vertex 0
    std::size_t stride = 0;          ///< bytes from one vertex to the next (0: tightly packed positions, 12)
    std::size_t positionOffset = 0;  ///< within a vertex: 3 floats, object space
    /// Within a vertex: 3 floats; -1: none, cubetrace computes area-weighted smooth normals.
    std::ptrdiff_t normalOffset = -1;
    std::ptrdiff_t uvOffset = -1;    ///< within a vertex: 2 floats (v = 0 the image's top row); -1: none
    unsigned indexBuffer = 0;        ///< GL buffer name holding the indices (GL_ELEMENT_ARRAY_BUFFER data)
    std::size_t indexCount = 0;      ///< a multiple of 3: counter-clockwise triangles
    std::size_t indexOffset = 0;     ///< bytes from the buffer's start to index 0
    bool indices16 = false;          ///< GL_UNSIGNED_SHORT indices instead of GL_UNSIGNED_INT
};

/// Reads the buffers back into a Mesh with this name, material (an index into the Scene's
/// materials) and placement. Throws Error(Usage) for a missing buffer, a layout that does not
/// fit a vertex in `stride`, more than 50 M vertices or indices, or a range past a buffer's end, and Error(Input) for a
/// non-finite coordinate or an index past vertexCount, naming which. Needs the context current.
Mesh meshFromHostBuffers(const HostMeshBuffers& buffers, std::string name, int material,
                         const glm::mat4& worldFromObject = glm::mat4(1.0f));

}  // namespace cubetrace
