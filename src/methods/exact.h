// Method `exact`: GPU ray tracing of every mirror pixel's reflected ray through a BVH of the
// whole scene (Embree's BVH builder, flattened; shaders/common/bvh.glsl), with the same rays,
// shading and bounce rule as everything else. The exact GPU path: a speed peer for cubemap
// tracing and the fallback for rays the probes leave unresolved.
#pragma once

#include <optional>
#include <string>

#include "methods/bvh.h"
#include "methods/method.h"

namespace cubetrace {

namespace binding {
// shaders/common/surface_textures.glsl
inline constexpr unsigned kSsboSurfaceTextures = 4;
inline constexpr unsigned kTexSurfaceTextures = 8;
}  // namespace binding

/// Every base colour texture of a scene in one SRGB8_ALPHA8 2D array texture, for shaders that
/// shade arbitrary hit points (layout and sampling rule: shaders/common/surface_textures.glsl).
class SurfaceTextures {
public:
    SurfaceTextures() = default;
    /// Throws Error(Input) when the largest texture or the texture count exceeds the GL limits.
    explicit SurfaceTextures(const Scene& scene);
    /// Binds the array texture and the per-material info buffer.
    void bind() const;

private:
    gl::Texture array_;
    gl::Buffer info_;
};

struct ExactOptions {
    /// Mirror surfaces a path may reflect off in total, the G-buffer's own included (>= 1).
    /// A path that meets a mirror with no bounce left ends there: status hit, radiance 0.
    int bounces = 3;
};

class ExactMethod final : public ReflectionMethod {
public:
    explicit ExactMethod(const gl::ShaderSources& shaders, const ExactOptions& options = {});
    std::string_view name() const override { return "exact"; }
    bool usesProbes() const override { return false; }
    bool countsBytes() const override { return true; }
    /// The registry makes methods without a scene, so the first trace() takes it from
    /// inputs.scene.scene() and calls prepare(); that first frame includes the BVH build.
    void trace(const FrameInputs& inputs, ReflectionTarget& target) override;

    /// Builds the BVH and uploads triangles and textures for `scene` now (again, if it was
    /// prepared before). trace() rebuilds by itself when the Scene it is given differs from
    /// the prepared one in address, name or mesh, triangle or material count; a caller that
    /// edits a scene in place otherwise must call this.
    void prepare(const Scene& scene) override;
    void meshesChanged(const Scene& scene, const std::vector<std::size_t>& meshes) override;
    void setBounces(int bounces);
    int bounces() const { return options_.bounces; }
    /// The BVH of the prepared scene; null before the first prepare()/trace().
    const GpuBvh* bvh() const { return bvh_ ? &*bvh_ : nullptr; }

private:
    // What trace() compares to notice a new scene: the address alone could repeat when one
    // scene is destroyed and the next is built in its place.
    struct SceneKey {
        const Scene* scene = nullptr;
        std::string name;
        std::size_t meshes = 0, triangles = 0, materials = 0;
        bool operator==(const SceneKey&) const = default;
    };
    static SceneKey keyOf(const Scene& scene);

    gl::Program program_;
    ExactOptions options_;
    std::optional<SceneKey> prepared_;
    std::optional<GpuBvh> bvh_;
    SurfaceTextures textures_;
};

}  // namespace cubetrace
