// Method `planar`: the exact two-pass mirror for a flat reflector, as renderers have drawn
// planar mirrors for decades. Pass 1 draws the scene reflected about the mirror's plane from
// the real camera, clipped to the camera's side of the plane (gl_ClipDistance), storing the
// radiance and the real (un-reflected) position of what is seen. Pass 2 gives every mirror
// pixel what pass 1 saw at the same pixel: the reflected ray through a pixel centre is the
// camera ray through that centre, reflected, so the rasterizer samples exactly the G-buffer's
// rays. Exact up to rasterization, but only for one flat mirror.
#pragma once

#include <cstddef>
#include <optional>

#include "methods/method.h"

namespace cubetrace {

/// The plane of a flat mirror: dot(normal, x) + offset = 0, normal of unit length.
struct MirrorPlane {
    std::size_t mesh = 0;  ///< the mirror mesh
    glm::dvec3 normal{0.0, 0.0, 1.0};
    double offset = 0.0;
    double maxDeviation = 0.0;  ///< largest distance of a mirror vertex from the plane
};

/// Fits the plane of the scene's one mirror; std::nullopt when the scene has no mirror. Throws
/// Error(Usage) "planar needs a planar mirror" when there is more than one mirror, or the
/// mirror is not flat within kPlanarTolerance of its bounds' diagonal.
std::optional<MirrorPlane> fitMirrorPlane(const Scene& scene);

/// Flatness tolerance, relative to the mirror's bounds diagonal: far above float rounding of
/// transformed vertices (~1e-7), far below any curvature that shows (the `panel` mirror
/// bulges by about a tenth of its size).
inline constexpr double kPlanarTolerance = 1e-4;

class PlanarMethod final : public ReflectionMethod {
public:
    PlanarMethod(const gl::ShaderSources& shaders, const Scene& scene);
    std::string_view name() const override { return "planar"; }
    bool usesProbes() const override { return false; }
    void trace(const FrameInputs& inputs, ReflectionTarget& target) override;
    /// Refits the plane: the mirror may have moved or turned.
    void prepare(const Scene& scene) override { plane_ = fitMirrorPlane(scene); }
    /// The mirror's plane; std::nullopt for a scene without a mirror (nothing to trace).
    const std::optional<MirrorPlane>& plane() const { return plane_; }

private:
    /// Pass 1's target, made at the reflection target's size on first use.
    struct MirroredView {
        int width = 0, height = 0;
        gl::Texture radiance;  ///< RGBA16F: shaded radiance of the real point seen
        gl::Texture position;  ///< RGBA32F: real world position, w = 1 where covered
        gl::Texture depth;
        gl::Framebuffer framebuffer;
    };
    void makeView(int width, int height);

    gl::Program mirroredProgram_, resolveProgram_;
    gl::VertexArray emptyVao_;
    const Scene& scene_;
    std::optional<MirrorPlane> plane_;
    MirroredView view_;
};

}  // namespace cubetrace
