// Procedural meshes and textures for the built-in scenes and the tests. Internal to src/scene/.
//
// Every generator returns a Mesh in its own object space, centred on the origin, with unit
// outward normals (inward for the room), counter-clockwise front faces and uvs in [0, 1]
// (v = 0 is the texture's top row). The uvs never leave [0, 1], so no texture wrap mode is
// assumed anywhere: repetition (floor checkers) is baked into the texture instead.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include <glm/glm.hpp>

#include <cubetrace/scene.h>

namespace cubetrace {

// ---- meshes ------------------------------------------------------------------------------

/// Sphere about the Y axis: `segments` around, `rings` from pole to pole. Normals are exactly
/// position / radius; v = 0 at the north pole (+Y), u increases eastward seen from outside.
Mesh makeUvSphere(float radius, int segments, int rings);

/// Flat-shaded box: 24 vertices (4 per face, so each face has its own normal), 12 triangles.
/// Side faces show their texture upright seen from outside.
Mesh makeBox(glm::vec3 halfExtents);

/// The walls of a room, in the order of makeRoom's array, named by roomWallName.
/// North is -Z (where a default OpenGL camera looks), east is +X.
enum class RoomWall { North, South, East, West, Floor, Ceiling };
inline constexpr int kRoomWallCount = 6;

/// "wall-north", "wall-south", "wall-east", "wall-west", "floor", "ceiling".
const char* roomWallName(RoomWall wall);

/// Inward-facing box centred on the origin, one two-triangle mesh per wall so each can carry
/// its own material. The walls share their corner coordinates exactly, so the room is
/// watertight. Seen from inside, every texture is upright and unmirrored: for side walls
/// v = 0 is the top edge and u grows to the viewer's right; floor and ceiling have their
/// top (v = 0) at the north edge.
std::array<Mesh, kRoomWallCount> makeRoom(glm::vec3 halfExtents);

/// Torus about the Y axis in the XZ plane: `segments` around the axis, `sides` around the tube.
Mesh makeTorus(float majorRadius, float minorRadius, int segments, int sides);

/// An arc of a torus: the tube swept `arcDegrees` about the Y axis, centred on +Z (the arc's
/// middle at (0, 0, majorRadius)), ends open. A bent trim strip or handle.
Mesh makeTorusArc(float majorRadius, float minorRadius, float arcDegrees, int segments, int sides);

/// Cylinder along Y from -height/2 to +height/2; smooth sides, flat caps when `capped`.
Mesh makeCylinder(float radius, float height, int segments, bool capped);

/// Rectangle in the XZ plane facing +Y: `width` along X, `depth` along Z, two triangles.
/// Seen from above with -Z up the page, the texture is upright (v = 0 at the -Z edge), so a
/// rotation of +90 degrees about X stands it up facing +Z with v = 0 at the top.
Mesh makeQuad(float width, float depth);

/// A large smooth curved panel, the kind of class-A surface CAD review is about: the height
/// field z = f(x, y) over [-width/2, width/2] x [-height/2, height/2] with
///   f = -bendX x^2 - bendY y^2 + twist x y + rippleAmplitude sin(2 pi x / rippleWavelength) cos(pi y / height),
/// convex toward +Z (its front), with analytic normals. Single-sided.
struct FreeformPanelDesc {
    float width = 4.0f;
    float height = 2.5f;
    int columns = 128;  ///< quads along X
    int rows = 80;      ///< quads along Y
    float bendX = 0.08f;
    float bendY = 0.06f;
    float twist = 0.03f;
    float rippleAmplitude = 0.012f;
    float rippleWavelength = 1.7f;
};
Mesh makeFreeformPanel(const FreeformPanelDesc& desc = {});

/// The panel's height field and its object-space point at (x, y), so a scene can put a probe
/// on (or just in front of) the surface.
float freeformPanelHeight(const FreeformPanelDesc& desc, float x, float y);
glm::vec3 freeformPanelNormal(const FreeformPanelDesc& desc, float x, float y);

// ---- transforms --------------------------------------------------------------------------

/// worldFromObject = translate * rotateZ * rotateY * rotateX * scale: the object is scaled,
/// then rotated about X, then Y, then Z (world axes, degrees), then moved.
struct TransformDesc {
    glm::vec3 translation{0.0f};
    glm::vec3 rotationDegrees{0.0f};
    glm::vec3 scale{1.0f};
};
glm::mat4 makeTransform(const TransformDesc& desc);

// ---- textures (sRGB RGBA8, row 0 = top) -----------------------------------------------------

/// Linear [0, 1] to an sRGB-encoded byte (IEC 61966-2-1), rounded, clamped.
std::uint8_t encodeSrgb(float linear);

/// 256 x 256 wall texture that shows at a glance whether a reflection is flipped or shifted:
/// an 8 x 8 checkerboard in two tones of `hue` (linear RGB), darkened toward the bottom, a
/// large outlined "F" (asymmetric under both horizontal and vertical flips) left of centre,
/// and variant + 1 marker squares along the top right so walls of similar hue still differ.
Texture makeWallTexture(glm::vec3 hue, int variant);

struct CheckerTextureDesc {
    std::string name = "checker";
    int size = 512;   ///< width = height in texels
    int cells = 16;   ///< squares along each side
    glm::vec3 colorA{0.8f};  ///< linear RGB of the top-left square
    glm::vec3 colorB{0.2f};
};
Texture makeCheckerTexture(const CheckerTextureDesc& desc);

}  // namespace cubetrace
