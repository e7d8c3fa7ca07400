// Method `planar`: the exact two-pass mirror for a flat reflector, as renderers have drawn
// planar mirrors for decades. Pass 1 draws the scene reflected about the mirror's plane from
// the real camera, clipped to the camera's side of the plane (gl_ClipDistance), storing the
// radiance and the real (un-reflected) position of what is seen. Pass 2 gives every mirror
// pixel what pass 1 saw at the same pixel: the reflected ray through a pixel centre is the
// camera ray through that centre, reflected, so the rasterizer samples exactly the G-buffer's
// rays. Exact up to rasterization, but only for one flat mirror.
#pragma once

#include <cstddef>

#include "methods/method.h"

namespace cubetrace {

/// The plane of a flat mirror: dot(normal, x) + offset = 0, normal of unit length.
struct MirrorPlane {
    std::size_t mesh = 0;  ///< the mirror mesh
    glm::dvec3 normal{0.0, 0.0, 1.0};
    double offset = 0.0;
    double maxDeviation = 0.0;  ///< largest distance of a mirror vertex from the plane
};

/// Fits the plane of the scene's one mirror. Throws Error(Usage) "planar needs a planar
/// mirror" when there is more than one mirror, or the mirror is not flat within 1e-4 of its
/// bounds' diagonal; std::nullopt-like empty result (mesh = SIZE_MAX) when there is none.
MirrorPlane fitMirrorPlane(const Scene& scene);

class PlanarMethod final : public ReflectionMethod {
public:
    PlanarMethod(const gl::ShaderSources& shaders, const Scene& scene);
    std::string_view name() const override { return "planar"; }
    bool usesProbes() const override { return false; }
    void trace(const FrameInputs& inputs, ReflectionTarget& target) override;
    const MirrorPlane& plane() const { return plane_; }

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
    MirrorPlane plane_;
    MirroredView view_;
};

}  // namespace cubetrace
