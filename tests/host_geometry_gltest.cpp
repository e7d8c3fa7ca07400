// meshFromHostBuffers: a host's vertex and index buffers read back into a Mesh — every
// attribute where the layout says, normals computed where it has none, and clear errors for a
// missing buffer, a range past a buffer's end, an index past the vertices or a NaN.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include <cubetrace/error.h>
#include <cubetrace/host_geometry.h>
#include <cubetrace/renderer.h>

#include "gl/gl.h"
#include "scene/mesh_builder.h"
#include "testsupport/gl_fixture.h"

namespace cubetrace {
namespace {

class HostGeometryGlTest : public test::GlTest {};

/// A host's buffers for `mesh`: 16 bytes of something else, then interleaved vertices of 40
/// bytes (an id, the position, 4 bytes of padding, the normal, the uv), and 16-bit indices
/// after 6 bytes of other indices.
struct HostBuffers {
    GLuint vertices = 0, indices = 0;
    HostMeshBuffers layout;
    explicit HostBuffers(const Mesh& mesh, bool withNormals = true) {
        constexpr std::size_t stride = 40, head = 16;
        std::vector<std::uint8_t> v(head + mesh.positions.size() * stride, 0xAB);
        for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
            std::uint8_t* p = v.data() + head + i * stride;
            std::memcpy(p + 4, &mesh.positions[i], 12);
            std::memcpy(p + 20, &mesh.normals[i], 12);
            std::memcpy(p + 32, &mesh.uvs[i], 8);
        }
        std::vector<std::uint16_t> x(3, 7);
        for (std::uint32_t i : mesh.indices) x.push_back(std::uint16_t(i));
        glCreateBuffers(1, &vertices);
        glNamedBufferStorage(vertices, GLsizeiptr(v.size()), v.data(), GL_DYNAMIC_STORAGE_BIT);
        glCreateBuffers(1, &indices);
        glNamedBufferStorage(indices, GLsizeiptr(x.size() * 2), x.data(), 0);
        layout = {.vertexBuffer = vertices, .vertexCount = mesh.positions.size(), .vertexOffset = head, .stride = stride,
                  .positionOffset = 4, .normalOffset = withNormals ? 20 : -1, .uvOffset = 32, .indexBuffer = indices,
                  .indexCount = mesh.indices.size(), .indexOffset = 6, .indices16 = true};
    }
    ~HostBuffers() {
        glDeleteBuffers(1, &vertices);
        glDeleteBuffers(1, &indices);
    }
};

ErrorKind kindOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.kind();
    }
    return ErrorKind::Internal;  // nothing thrown
}

TEST_F(HostGeometryGlTest, TheHostsBuffersBecomeTheSameMesh) {
    const Mesh sphere = makeUvSphere(0.5f, 24, 12);
    const HostBuffers host(sphere);
    const glm::mat4 place = glm::translate(glm::mat4(1.0f), glm::vec3(1.0f, 2.0f, 3.0f));
    const Mesh m = meshFromHostBuffers(host.layout, "host sphere", 2, place);
    EXPECT_EQ(m.name, "host sphere");
    EXPECT_EQ(m.material, 2);
    EXPECT_EQ(m.worldFromObject, place);
    ASSERT_EQ(m.positions.size(), sphere.positions.size());
    EXPECT_EQ(m.indices, sphere.indices);
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        EXPECT_EQ(m.positions[i], sphere.positions[i]) << i;
        EXPECT_NEAR(glm::dot(m.normals[i], sphere.normals[i]), 1.0f, 1e-6f) << i;
        EXPECT_EQ(m.uvs[i], sphere.uvs[i]) << i;
    }
    // Without normals: area-weighted smooth ones, close to the surface's own (a torus: a
    // sphere's poles touch only degenerate triangles, whose vertices get no smooth normal).
    const Mesh torus = makeTorus(0.5f, 0.2f, 32, 16);
    const HostBuffers bare(torus, false);
    const Mesh n = meshFromHostBuffers(bare.layout, "bare", 0);
    float worst = 1.0f;
    for (std::size_t i = 0; i < n.normals.size(); ++i) worst = std::min(worst, glm::dot(n.normals[i], torus.normals[i]));
    EXPECT_GT(worst, 0.95f) << "computed normals";
}

TEST_F(HostGeometryGlTest, AFrameWithTheHostsMeshIsTheSameFrame) {
    // The torus scene with its mirror taken from a host's buffers renders the same picture.
    Scene scene = loadScene("torus");
    const RenderOptions options{.width = 48, .height = 48, .probeSize = 32};
    Image before;
    {
        Renderer r(scene, options);
        before = r.render();
    }
    std::size_t mirror = 0;
    while (!scene.isMirror(scene.meshes[mirror])) ++mirror;
    const HostBuffers host(scene.meshes[mirror]);
    const Mesh& own = scene.meshes[mirror];
    scene.meshes[mirror] = meshFromHostBuffers(host.layout, own.name, own.material, own.worldFromObject);
    Renderer r(scene, options);
    EXPECT_TRUE(r.render().rgba == before.rgba);
}

TEST_F(HostGeometryGlTest, BadBuffersAreClearErrors) {
    Mesh tri;
    tri.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    tri.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
    tri.uvs = {{0, 0}, {1, 0}, {0, 1}};
    tri.indices = {0, 1, 2};
    const HostBuffers host(tri);
    HostMeshBuffers b = host.layout;
    b.vertexBuffer = 0;
    EXPECT_EQ(kindOf([&] { meshFromHostBuffers(b, "t", 0); }), ErrorKind::Usage) << "no vertex buffer";
    b = host.layout;
    b.vertexCount = 4;  // one vertex past the buffer's end
    EXPECT_EQ(kindOf([&] { meshFromHostBuffers(b, "t", 0); }), ErrorKind::Usage) << "past the end";
    b = host.layout;
    b.uvOffset = 36;  // 8 bytes at 36 of a 40-byte vertex
    EXPECT_EQ(kindOf([&] { meshFromHostBuffers(b, "t", 0); }), ErrorKind::Usage) << "uv past the vertex";
    b = host.layout;
    b.indexCount = 2;
    EXPECT_EQ(kindOf([&] { meshFromHostBuffers(b, "t", 0); }), ErrorKind::Usage) << "not triangles";
    b = host.layout;
    b.positionOffset = std::numeric_limits<std::size_t>::max() - 3;  // passed as "no attribute" and read before the data
    EXPECT_EQ(kindOf([&] { meshFromHostBuffers(b, "t", 0); }), ErrorKind::Usage) << "a huge position offset";
    b = host.layout;
    b.stride = std::numeric_limits<std::size_t>::max() / 2;  // (count - 1) * stride wraps
    b.positionOffset = 0;
    EXPECT_EQ(kindOf([&] { meshFromHostBuffers(b, "t", 0); }), ErrorKind::Usage) << "a stride that overflows";
    b = host.layout;
    b.indexCount = std::numeric_limits<std::size_t>::max() / 2 * 2 / 3 * 3;  // a multiple of 3 whose bytes wrap
    EXPECT_EQ(kindOf([&] { meshFromHostBuffers(b, "t", 0); }), ErrorKind::Usage) << "an index count that overflows";
    b = host.layout;
    b.vertexCount = 2;  // index 2 is past the vertices
    EXPECT_EQ(kindOf([&] { meshFromHostBuffers(b, "t", 0); }), ErrorKind::Input) << "index past the vertices";
    const float nan = std::numeric_limits<float>::quiet_NaN();
    glNamedBufferSubData(host.vertices, 16 + 40 + 4, 4, &nan);  // x of vertex 1
    b = host.layout;
    EXPECT_EQ(kindOf([&] { meshFromHostBuffers(b, "t", 0); }), ErrorKind::Input) << "NaN";
}

}  // namespace
}  // namespace cubetrace
