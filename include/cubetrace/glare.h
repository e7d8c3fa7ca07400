// Glare from mirrors (docs/glare.md): which mirror pixels of an eye's view show the sun, and
// the illuminance they send into the eye. The reflected paths from the eye do not depend on
// where the sun is, so one traced frame answers every sun position: record where each mirror
// pixel's path leaves the scene (its direction, the pixel's footprint on the sky and the
// reflectance along the path), then per sun position intersect the sun's disk with those
// footprints.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include <cubetrace/renderer.h>
#include <cubetrace/scene.h>

namespace cubetrace {

/// How one mirror pixel's reflected path ended.
enum class GlareExitKind : std::uint8_t {
    Sky,         ///< it leaves the scene: the sun can be seen along `direction`
    Blocked,     ///< it ends on a surface (or on a mirror with the bounce budget spent)
    Unresolved,  ///< no probe decided and the policy left it so (`--unresolved flag` or `envmap`)
};

/// How the exit direction varies over a mirror pixel, so that a sun's image smaller than the
/// pixel is found and weighted (docs/glare.md, "Footprints"). The exit at the sub-pixel offset
/// (a, b) in [-1/2, 1/2]^2 (x right, y up, in pixels):
/// - a path that leaves straight off the first mirror: reflect(view(a, b), normal(a, b)), the
///   eye ray and the part of the mirror's normal across it each to first order in (a, b), the
///   normal rebuilt to unit length; no mirror where that part reaches length 1 (past the
///   silhouette). Exact for a sphere's outline up to the eye ray's curvature.
/// - a path that bounced on: bilinear between the exits at the pixel's corners, the means of
///   the four pixels around each that left the same way.
///
/// Straight paths also carry where they start on the mirror, to first order (lamps at a finite
/// distance need the ray tube, not only its directions).
struct GlareFootprint {
    bool straight = true;
    glm::vec3 origin{0.0f}, originDx{0.0f}, originDy{0.0f};
    glm::vec3 view{0.0f}, viewDx{0.0f}, viewDy{0.0f};
    glm::vec3 across{0.0f}, acrossDx{0.0f}, acrossDy{0.0f};
    std::array<glm::vec3, 4> corners{};  ///< (-,-), (+,-), (+,+), (-,+)
    float spread = 0.0f;                 ///< bound on the angle from the centre's exit to any in the pixel, radians

    /// The unit exit direction at (a, b), and whether the mirror covers that point.
    glm::vec3 exit(float a, float b, bool* covered = nullptr) const;
};

/// Where one mirror pixel's path leaves the scene.
struct GlareExit {
    std::uint32_t pixel = 0;  ///< y * width + x, GL row order (row 0 = bottom)
    GlareExitKind kind = GlareExitKind::Blocked;
    std::uint8_t bounces = 0;   ///< mirror reflections after the first
    std::uint32_t mirror = 0;   ///< mesh index of the first mirror (the one the eye sees)
    glm::vec3 direction{0.0f};  ///< unit direction the path leaves in (kind Sky)
    /// Luminance (Rec. 709 weights) of the product of the reflectances of every mirror on the
    /// path, the first one's included.
    float reflectance = 0.0f;
    float solidAngle = 0.0f;  ///< the pixel's solid angle seen from the eye, sr
    glm::vec3 view{0.0f};     ///< unit direction from the eye through the pixel centre
    /// Length of the path's first segment, off the first mirror: +inf where it leaves the
    /// scene, the distance to what blocks it, NaN where unknown (the path bounced on, or was
    /// unresolved). A lamp nearer than this is seen.
    float segment = std::numeric_limits<float>::quiet_NaN();
    /// The pixel's exits: kind Sky, and straight paths that are blocked (lamps before the
    /// blocker are seen).
    GlareFootprint footprint;
};

/// Every mirror pixel of one eye's view.
struct GlareView {
    int width = 0, height = 0;
    Camera camera;                 ///< the eye: camera.position
    std::vector<GlareExit> exits;  ///< one per mirror pixel, in pixel order
    std::size_t sky = 0, blocked = 0, unresolved = 0;
    /// Pixels leaving the scene straight off a mirror with no pixel of that mirror beside them
    /// along x or along y (a part under two pixels across): their footprint takes the mirror
    /// as flat that way, and a curved part's glare can come out far too bright or too dim
    /// (docs/glare.md, "Footprints"). A finer frame resolves them.
    std::size_t thin = 0;
};

struct GlareViewOptions {
    /// Take the exits from Embree tracing the frame's own G-buffer rays (the reference)
    /// instead of from the method's results.
    bool reference = false;
    /// Reference only: reflections a path may have, the first mirror's included.
    int bounces = 3;
    /// Reference only: called with (done, total) rays while it traces; may be empty.
    std::function<void(std::size_t, std::size_t)> progress = {};
};

/// The exits of a frame that Renderer::render(&stats, &capture) drew of `scene` with a method
/// that records them (cubetrace, cubetrace-dda, cubetrace-linear, exact); `camera` is the
/// camera it was drawn with. Needs no GL context. Throws Error(Usage) for an incomplete
/// capture.
GlareView glareView(const Scene& scene, const Camera& camera, const FrameCapture& capture,
                    const GlareViewOptions& options = {});

/// Whether a method's frames record exit directions (glareView can read them):
/// MethodInfo::recordsExits; false for an unknown name.
bool methodRecordsExits(std::string_view method);

/// The smallest sun diameter evaluateGlare takes, degrees: below it the float footprints'
/// precision, not the sun, sets the result (1e-4 degrees read 95 % too bright).
inline constexpr double kMinSunDiameterDegrees = 0.01;

/// The sun: a disk of uniform luminance.
struct Sun {
    glm::vec3 direction{0.0f, 1.0f, 0.0f};  ///< unit direction from the scene toward the sun
    double illuminanceLx = 100000.0;        ///< illuminance at normal incidence, lx
    double diameterDegrees = 0.53;          ///< apparent diameter
};

/// The direction toward the sun at azimuth and elevation in degrees: elevation above the
/// horizontal plane (+Y up), azimuth from +Z toward +X (docs/glare.md).
glm::vec3 sunDirection(double azimuthDegrees, double elevationDegrees);

/// Glare seen in one part of a view: a first mirror's pixels, or all of them (GlareResult).
struct GlareSource {
    double illuminanceLx = 0.0;  ///< at the eye, lx
    std::size_t pixels = 0;      ///< mirror pixels that show part of the sun
    /// Illuminance-weighted mean of the directions from the eye toward those pixels (unit; 0
    /// without glare), and of the pixels themselves (x right, y down from the top-left corner,
    /// pixel centres at +0.5; -1 without glare).
    glm::vec3 direction{0.0f};
    glm::vec2 pixel{-1.0f};
};

/// What the sun adds at the eye through the mirrors of one view: the whole view's glare (the
/// illuminance at the eye is the sum over mirror pixels of sun luminance x path reflectance x
/// the solid angle of sun seen in the pixel, each measured normal to the direction it arrives
/// from), and its parts.
struct GlareResult : GlareSource {
    double solidAngleSr = 0.0;      ///< solid angle of the sun's images seen from the eye
    double brightestPixelLx = 0.0;  ///< the most one pixel adds
    /// The glare by first mirror (mesh index), and its illuminance by the bounces after it.
    std::map<std::uint32_t, GlareSource> byMirror;
    std::map<int, double> byBounces;
};

/// The sun's glare in a view: one pass over its exits. With `pixelLux`, also each pixel's
/// share (width x height, GL row order).
GlareResult evaluateGlare(const GlareView& view, const Sun& sun, std::vector<float>* pixelLux = nullptr);

/// A lamp's glare (a point or spot light) seen straight in the first mirror: the pixel whose
/// ray tube holds the lamp, before anything blocks the path, adds intensity toward the mirror x
/// reflectance x the pixel's solid angle / the tube's cross-section at the lamp. solidAngleSr
/// is 0 (a point). Lamps seen only after further bounces are not counted (docs/glare.md).
GlareResult evaluateLampGlare(const GlareView& view, const PunctualLight& lamp, std::vector<float>* pixelLux = nullptr);

}  // namespace cubetrace
