// Method `parallax`: the parallax-corrected reflection probe of game engines (S. Lagarde and
// A. Zanuttini, "Local image-based lighting with parallax-corrected cubemaps", SIGGRAPH 2012):
// the reflected ray is intersected with a proxy box around the scene, from the inside, and the
// probe is looked up toward that intersection instead of along the ray. Exact where the scene
// is that box (walls of a box room seen from inside it), wrong for everything else.
#pragma once

#include <optional>

#include "methods/method.h"

namespace cubetrace {

struct ParallaxOptions {
    /// The proxy box in world space; std::nullopt = the scene's world bounds (every mesh, the
    /// mirrors included), which is the tight box of a box room.
    std::optional<Bounds> box = std::nullopt;
};

class ParallaxMethod final : public ReflectionMethod {
public:
    ParallaxMethod(const gl::ShaderSources& shaders, const Scene& scene, const ParallaxOptions& options = {});
    std::string_view name() const override { return "parallax"; }
    bool usesProbes() const override { return true; }
    void trace(const FrameInputs& inputs, ReflectionTarget& target) override;
    /// Refits the default proxy box to the scene's bounds, which an edit may have changed.
    void prepare(const Scene& scene) override { box_ = options_.box ? *options_.box : scene.worldBounds(); }
    const Bounds& box() const { return box_; }

private:
    ParallaxOptions options_;
    gl::Program program_;
    gl::VertexArray emptyVao_;
    gl::Sampler linear_, nearest_;
    Bounds box_;
};

}  // namespace cubetrace
