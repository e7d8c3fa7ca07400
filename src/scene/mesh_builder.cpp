// Procedural meshes and textures. One grid builder makes every smooth surface (sphere, torus,
// cylinder side, freeform panel) and one face builder every flat rectangle (box, room, quad),
// so winding and uv conventions are decided in exactly two places.
#include "scene/mesh_builder.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include <cubetrace/error.h>

namespace cubetrace {

namespace {

struct Vertex {
    glm::vec3 position;
    glm::vec3 normal;
    glm::vec2 uv;
};

void pushVertex(Mesh& mesh, const Vertex& v) {
    mesh.positions.push_back(v.position);
    mesh.normals.push_back(v.normal);
    mesh.uvs.push_back(v.uv);
}

// Appends triangle (a, b, c), reordered if needed so that it is counter-clockwise seen from
// the side its vertex normals point to: the generators then only have to get the normals
// right, and front faces follow. A triangle with two coincident corners (the collapsed first
// and last rows of a sphere) is dropped, so no mesh carries zero-area triangles.
void pushTriangle(Mesh& mesh, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    const glm::vec3 pa = mesh.positions[a], pb = mesh.positions[b], pc = mesh.positions[c];
    if (pa == pb || pb == pc || pc == pa) return;
    const glm::vec3 shading = mesh.normals[a] + mesh.normals[b] + mesh.normals[c];
    if (glm::dot(glm::cross(pb - pa, pc - pa), shading) < 0.0f) std::swap(b, c);
    mesh.indices.insert(mesh.indices.end(), {a, b, c});
}

// Appends a (rows + 1) x (columns + 1) vertex grid, vertexAt(i, j) giving row i and column j,
// and two triangles per cell. Seams (sphere meridian, torus tube) are duplicated vertices
// with different uvs but bit-identical positions, so the surface stays watertight.
template <typename VertexAt>
void addGrid(Mesh& mesh, int rows, int columns, VertexAt vertexAt) {
    const auto base = static_cast<std::uint32_t>(mesh.positions.size());
    const std::size_t vertexCount = std::size_t(rows + 1) * std::size_t(columns + 1);
    mesh.positions.reserve(mesh.positions.size() + vertexCount);
    mesh.normals.reserve(mesh.normals.size() + vertexCount);
    mesh.uvs.reserve(mesh.uvs.size() + vertexCount);
    mesh.indices.reserve(mesh.indices.size() + std::size_t(rows) * std::size_t(columns) * 6);
    for (int i = 0; i <= rows; ++i)
        for (int j = 0; j <= columns; ++j) pushVertex(mesh, vertexAt(i, j));
    const auto stride = static_cast<std::uint32_t>(columns + 1);
    for (int i = 0; i < rows; ++i) {
        for (int j = 0; j < columns; ++j) {
            const std::uint32_t a = base + std::uint32_t(i) * stride + std::uint32_t(j);
            const std::uint32_t b = a + 1, d = a + stride, c = d + 1;
            pushTriangle(mesh, a, b, c);
            pushTriangle(mesh, a, c, d);
        }
    }
}

// cos and sin of 2 pi k / n for k = 0..n, with entry n a copy of entry 0, so a closed loop
// ends exactly where it started (sin(2 pi) is not 0 in floating point).
struct Circle {
    std::vector<float> cos, sin;
    explicit Circle(int n) : cos(std::size_t(n) + 1), sin(std::size_t(n) + 1) {
        for (int k = 0; k < n; ++k) {
            const double a = 2.0 * std::numbers::pi * k / n;
            cos[std::size_t(k)] = float(std::cos(a));
            sin[std::size_t(k)] = float(std::sin(a));
        }
        cos[std::size_t(n)] = cos[0];
        sin[std::size_t(n)] = sin[0];
    }
};

// Appends the rectangle of an axis-aligned box with half extents `halfExtents` that lies on
// the `side` (a signed unit axis) of the origin, facing `normal` (`side` for a box, `-side`
// for a room). `up` is where the texture's top points, seen by a viewer looking at the face
// against its normal; u grows to that viewer's right.
void addBoxFace(Mesh& mesh, glm::vec3 side, glm::vec3 normal, glm::vec3 up, glm::vec3 halfExtents) {
    const glm::vec3 right = glm::cross(-normal, up);
    // Every term is +-halfExtents on its own axis, so the corners are exact sums and
    // neighbouring faces share their corner coordinates bit for bit.
    const glm::vec3 centre = side * halfExtents;
    const glm::vec3 halfRight = right * halfExtents;
    const glm::vec3 halfUp = up * halfExtents;
    const auto base = static_cast<std::uint32_t>(mesh.positions.size());
    pushVertex(mesh, {centre - halfRight + halfUp, normal, {0.0f, 0.0f}});
    pushVertex(mesh, {centre + halfRight + halfUp, normal, {1.0f, 0.0f}});
    pushVertex(mesh, {centre + halfRight - halfUp, normal, {1.0f, 1.0f}});
    pushVertex(mesh, {centre - halfRight - halfUp, normal, {0.0f, 1.0f}});
    pushTriangle(mesh, base, base + 1, base + 2);
    pushTriangle(mesh, base, base + 2, base + 3);
}

constexpr glm::vec3 kX{1.0f, 0.0f, 0.0f}, kY{0.0f, 1.0f, 0.0f}, kZ{0.0f, 0.0f, 1.0f};

// A linear-RGB image that is encoded to sRGB bytes once at the end.
struct Canvas {
    int size;
    std::vector<glm::vec3> texels;
    explicit Canvas(int s) : size(s), texels(std::size_t(s) * std::size_t(s)) {}
    glm::vec3& at(int x, int y) { return texels[std::size_t(y) * std::size_t(size) + std::size_t(x)]; }
    // Fills [x0, x1) x [y0, y1), clipped to the image; y grows downward (row 0 = top).
    void fill(int x0, int y0, int x1, int y1, glm::vec3 color) {
        for (int y = std::max(y0, 0); y < std::min(y1, size); ++y)
            for (int x = std::max(x0, 0); x < std::min(x1, size); ++x) at(x, y) = color;
    }
    Texture toTexture(std::string name) const {
        Texture t{std::move(name), size, size, std::vector<std::uint8_t>(texels.size() * 4)};
        for (std::size_t i = 0; i < texels.size(); ++i) {
            t.rgba[4 * i + 0] = encodeSrgb(texels[i].r);
            t.rgba[4 * i + 1] = encodeSrgb(texels[i].g);
            t.rgba[4 * i + 2] = encodeSrgb(texels[i].b);
            t.rgba[4 * i + 3] = 255;
        }
        return t;
    }
};

struct Rect {
    int x0, y0, x1, y1;
};

}  // namespace

// ---- meshes ------------------------------------------------------------------------------

Mesh makeUvSphere(float radius, int segments, int rings) {
    CT_CHECK(radius > 0.0f && segments >= 3 && rings >= 2)
        << "uv sphere radius " << radius << ", " << segments << " segments, " << rings << " rings";
    Mesh mesh;
    mesh.name = "uv-sphere";
    const Circle around(segments);
    addGrid(mesh, rings, segments, [&](int i, int j) {
        // The poles are set exactly, so the first and last rows collapse to one point and
        // addGrid drops their degenerate triangles instead of keeping slivers.
        const double theta = std::numbers::pi * i / rings;
        const float s = (i == 0 || i == rings) ? 0.0f : float(std::sin(theta));
        const float y = i == 0 ? 1.0f : i == rings ? -1.0f : float(std::cos(theta));
        // phi = 0 faces +Z and grows toward +X: eastward, to the right of a viewer on +Z.
        const glm::vec3 n(s * around.sin[std::size_t(j)], y, s * around.cos[std::size_t(j)]);
        return Vertex{radius * n, n, {float(j) / float(segments), float(i) / float(rings)}};
    });
    return mesh;
}

Mesh makeBox(glm::vec3 halfExtents) {
    CT_CHECK(halfExtents.x > 0.0f && halfExtents.y > 0.0f && halfExtents.z > 0.0f) << "box half extents must be positive";
    Mesh mesh;
    mesh.name = "box";
    for (const glm::vec3 n : {kX, -kX, kZ, -kZ}) addBoxFace(mesh, n, n, kY, halfExtents);
    addBoxFace(mesh, kY, kY, -kZ, halfExtents);
    addBoxFace(mesh, -kY, -kY, kZ, halfExtents);
    return mesh;
}

const char* roomWallName(RoomWall wall) {
    switch (wall) {
        case RoomWall::North: return "wall-north";
        case RoomWall::South: return "wall-south";
        case RoomWall::East: return "wall-east";
        case RoomWall::West: return "wall-west";
        case RoomWall::Floor: return "floor";
        case RoomWall::Ceiling: return "ceiling";
    }
    return "wall";
}

std::array<Mesh, kRoomWallCount> makeRoom(glm::vec3 halfExtents) {
    CT_CHECK(halfExtents.x > 0.0f && halfExtents.y > 0.0f && halfExtents.z > 0.0f) << "room half extents must be positive";
    struct Wall {
        RoomWall wall;
        glm::vec3 normal;  // inward
        glm::vec3 up;
    };
    // Floor and ceiling have north (-Z) at the top of the texture, as on a map.
    const Wall walls[kRoomWallCount] = {
        {RoomWall::North, kZ, kY},  {RoomWall::South, -kZ, kY},   {RoomWall::East, -kX, kY},
        {RoomWall::West, kX, kY},   {RoomWall::Floor, kY, -kZ},   {RoomWall::Ceiling, -kY, -kZ},
    };
    std::array<Mesh, kRoomWallCount> out;
    for (const Wall& w : walls) {
        Mesh& mesh = out[std::size_t(w.wall)];
        mesh.name = roomWallName(w.wall);
        addBoxFace(mesh, -w.normal, w.normal, w.up, halfExtents);
    }
    return out;
}

Mesh makeTorus(float majorRadius, float minorRadius, int segments, int sides) {
    CT_CHECK(minorRadius > 0.0f && majorRadius > minorRadius && segments >= 3 && sides >= 3)
        << "torus radii " << majorRadius << " / " << minorRadius << ", " << segments << " x " << sides;
    Mesh mesh;
    mesh.name = "torus";
    const Circle around(segments), tube(sides);
    addGrid(mesh, sides, segments, [&](int i, int j) {
        const float cu = around.cos[std::size_t(j)], su = around.sin[std::size_t(j)];
        const float cv = tube.cos[std::size_t(i)], sv = tube.sin[std::size_t(i)];
        const glm::vec3 n(cv * su, sv, cv * cu);
        const glm::vec3 ringCentre(majorRadius * su, 0.0f, majorRadius * cu);
        return Vertex{ringCentre + minorRadius * n, n, {float(j) / float(segments), float(i) / float(sides)}};
    });
    return mesh;
}

Mesh makeTorusArc(float majorRadius, float minorRadius, float arcDegrees, int segments, int sides) {
    CT_CHECK(minorRadius > 0.0f && majorRadius > minorRadius && arcDegrees > 0.0f && arcDegrees < 360.0f && segments >= 1 &&
             sides >= 3)
        << "torus arc radii " << majorRadius << " / " << minorRadius << ", " << arcDegrees << " degrees, " << segments
        << " x " << sides;
    Mesh mesh;
    mesh.name = "torus-arc";
    const Circle tube(sides);
    const double arc = glm::radians(double(arcDegrees));
    addGrid(mesh, sides, segments, [&](int i, int j) {
        const double a = arc * (double(j) / double(segments) - 0.5);
        const float cu = float(std::cos(a)), su = float(std::sin(a));
        const float cv = tube.cos[std::size_t(i)], sv = tube.sin[std::size_t(i)];
        const glm::vec3 n(cv * su, sv, cv * cu);
        const glm::vec3 ringCentre(majorRadius * su, 0.0f, majorRadius * cu);
        return Vertex{ringCentre + minorRadius * n, n, {float(j) / float(segments), float(i) / float(sides)}};
    });
    return mesh;
}

Mesh makeCylinder(float radius, float height, int segments, bool capped) {
    CT_CHECK(radius > 0.0f && height > 0.0f && segments >= 3)
        << "cylinder radius " << radius << ", height " << height << ", " << segments << " segments";
    Mesh mesh;
    mesh.name = "cylinder";
    const Circle around(segments);
    const float top = 0.5f * height;
    addGrid(mesh, 1, segments, [&](int i, int j) {
        const glm::vec3 n(around.sin[std::size_t(j)], 0.0f, around.cos[std::size_t(j)]);
        return Vertex{glm::vec3(radius * n.x, i == 0 ? top : -top, radius * n.z), n,
                      {float(j) / float(segments), float(i)}};
    });
    if (capped) {
        for (const float y : {top, -top}) {
            const glm::vec3 n(0.0f, y > 0.0f ? 1.0f : -1.0f, 0.0f);
            const auto centre = static_cast<std::uint32_t>(mesh.positions.size());
            pushVertex(mesh, {{0.0f, y, 0.0f}, n, {0.5f, 0.5f}});
            for (int j = 0; j < segments; ++j) {
                const float s = around.sin[std::size_t(j)], c = around.cos[std::size_t(j)];
                // Same ring coordinates as the side, so cap and side meet without a crack.
                pushVertex(mesh, {{radius * s, y, radius * c}, n, {0.5f + 0.5f * s, 0.5f + 0.5f * c}});
            }
            for (int j = 0; j < segments; ++j) {
                pushTriangle(mesh, centre, centre + 1 + std::uint32_t(j),
                             centre + 1 + std::uint32_t((j + 1) % segments));
            }
        }
    }
    return mesh;
}

Mesh makeQuad(float width, float depth) {
    CT_CHECK(width > 0.0f && depth > 0.0f) << "quad size " << width << " x " << depth;
    Mesh mesh;
    mesh.name = "quad";
    addBoxFace(mesh, kY, kY, -kZ, glm::vec3(0.5f * width, 0.0f, 0.5f * depth));
    return mesh;
}

float freeformPanelHeight(const FreeformPanelDesc& d, float x, float y) {
    const double k = 2.0 * std::numbers::pi / d.rippleWavelength, m = std::numbers::pi / d.height;
    return float(-d.bendX * x * x - d.bendY * y * y + d.twist * x * y +
                 d.rippleAmplitude * std::sin(k * x) * std::cos(m * y));
}

glm::vec3 freeformPanelNormal(const FreeformPanelDesc& d, float x, float y) {
    // n = normalize(-df/dx, -df/dy, 1) for the surface (x, y, f(x, y)).
    const double k = 2.0 * std::numbers::pi / d.rippleWavelength, m = std::numbers::pi / d.height;
    const double fx = -2.0 * d.bendX * x + d.twist * y + d.rippleAmplitude * k * std::cos(k * x) * std::cos(m * y);
    const double fy = -2.0 * d.bendY * y + d.twist * x - d.rippleAmplitude * m * std::sin(k * x) * std::sin(m * y);
    return glm::vec3(glm::normalize(glm::dvec3(-fx, -fy, 1.0)));
}

Mesh makeFreeformPanel(const FreeformPanelDesc& d) {
    CT_CHECK(d.width > 0.0f && d.height > 0.0f && d.columns >= 1 && d.rows >= 1 && d.rippleWavelength > 0.0f)
        << "freeform panel " << d.width << " x " << d.height << ", " << d.columns << " x " << d.rows;
    Mesh mesh;
    mesh.name = "freeform-panel";
    addGrid(mesh, d.rows, d.columns, [&](int i, int j) {
        const float u = float(j) / float(d.columns), v = float(i) / float(d.rows);
        const float x = (u - 0.5f) * d.width, y = (0.5f - v) * d.height;  // row 0 is the top edge
        return Vertex{{x, y, freeformPanelHeight(d, x, y)}, freeformPanelNormal(d, x, y), {u, v}};
    });
    return mesh;
}

// ---- transforms --------------------------------------------------------------------------

glm::mat4 makeTransform(const TransformDesc& desc) {
    glm::mat4 m = glm::translate(glm::mat4(1.0f), desc.translation);
    m = glm::rotate(m, glm::radians(desc.rotationDegrees.z), kZ);
    m = glm::rotate(m, glm::radians(desc.rotationDegrees.y), kY);
    m = glm::rotate(m, glm::radians(desc.rotationDegrees.x), kX);
    return glm::scale(m, desc.scale);
}

// ---- textures ------------------------------------------------------------------------------

std::uint8_t encodeSrgb(float linear) {
    const float c = std::clamp(linear, 0.0f, 1.0f);
    const float s = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
    return static_cast<std::uint8_t>(std::lround(std::clamp(s, 0.0f, 1.0f) * 255.0f));
}

Texture makeWallTexture(glm::vec3 hue, int variant) {
    CT_CHECK(variant >= 0 && variant < 8) << "wall texture variant " << variant << " is not in [0, 8)";
    constexpr int kSize = 256, kCell = 32;
    Canvas canvas(kSize);
    for (int y = 0; y < kSize; ++y) {
        // Darker toward the bottom: a vertically flipped reflection shows its bright edge low.
        const float shade = 1.0f - 0.55f * float(y) / float(kSize - 1);
        for (int x = 0; x < kSize; ++x) {
            const float tone = ((x / kCell + y / kCell) % 2 == 0) ? 1.0f : 0.6f;
            canvas.at(x, y) = hue * (tone * shade);
        }
    }
    // A capital F left of centre (stem, top bar, shorter middle bar) and the variant's marker
    // squares, light with a black outline so they read on every hue. Outlines are drawn for
    // all parts first, so the parts of the F join without an outline between them.
    std::vector<Rect> parts = {{64, 40, 104, 216}, {64, 40, 184, 80}, {64, 112, 160, 148}};
    for (int k = 0; k <= variant; ++k) parts.push_back({228 - 24 * k, 12, 244 - 24 * k, 28});
    constexpr int kOutline = 5;
    for (const Rect& r : parts) canvas.fill(r.x0 - kOutline, r.y0 - kOutline, r.x1 + kOutline, r.y1 + kOutline, glm::vec3(0.005f));
    for (const Rect& r : parts) canvas.fill(r.x0, r.y0, r.x1, r.y1, glm::vec3(0.85f));
    return canvas.toTexture("wall-" + std::to_string(variant));
}

Texture makeCheckerTexture(const CheckerTextureDesc& desc) {
    CT_CHECK(desc.size > 0 && desc.cells > 0 && desc.cells <= desc.size)
        << "checker texture of " << desc.size << " texels with " << desc.cells << " cells";
    Canvas canvas(desc.size);
    for (int y = 0; y < desc.size; ++y) {
        for (int x = 0; x < desc.size; ++x) {
            const int cx = x * desc.cells / desc.size, cy = y * desc.cells / desc.size;
            canvas.at(x, y) = (cx + cy) % 2 == 0 ? desc.colorA : desc.colorB;
        }
    }
    return canvas.toTexture(desc.name);
}

}  // namespace cubetrace
