// The method registry.
#include <cubetrace/error.h>

#include "methods/cubetrace.h"
#include "methods/envmap.h"
#include "methods/exact.h"
#include "methods/method.h"
#include "methods/parallax.h"
#include "methods/planar.h"

namespace cubetrace {

const std::vector<MethodInfo>& reflectionMethods() {
    static const std::vector<MethodInfo> methods = {
        {"cubetrace", "cubemap tracing over the probes' min/max distance hierarchy (Hi-Z walk): cubetrace-dda's answers, few fetches", true},
        {"cubetrace-dda", "cubemap tracing, exact texel walk through the probes' depth (sub-texel, watertight), exact self-reflections", true},
        {"cubetrace-linear", "cubemap tracing as in the thesis: fixed --steps along the ray, secant refinement (baseline)", true},
        {"envmap", "environment map: one probe radiance lookup along the reflected direction (parallax-free)"},
        {"exact", "GPU ray tracing through a BVH of the whole scene (built by Embree): exact hits, up to --bounces mirrors", true},
        {"parallax", "parallax-corrected probe (Lagarde & Zanuttini 2012): look up toward the ray's exit from the scene's bounding box"},
        {"planar", "exact two-pass mirrored-camera render for one flat mirror (the planar scene); other scenes are refused"},
    };
    return methods;
}

std::unique_ptr<ReflectionMethod> makeReflectionMethod(std::string_view name, const gl::ShaderSources& shaders,
                                                       const Scene& scene, const RenderOptions& options) {
    if (name == "cubetrace")
        return std::make_unique<CubetraceMethod>(shaders, scene, cubetraceOptions(ProbeWalk::Hierarchical, options));
    if (name == "cubetrace-dda")
        return std::make_unique<CubetraceMethod>(shaders, scene, cubetraceOptions(ProbeWalk::Dda, options));
    if (name == "cubetrace-linear")
        return std::make_unique<CubetraceMethod>(shaders, scene, cubetraceOptions(ProbeWalk::Linear, options));
    if (name == "envmap") return std::make_unique<EnvmapMethod>(shaders);
    if (name == "exact") {
        auto exact = std::make_unique<ExactMethod>(shaders, ExactOptions{.bounces = options.bounces});
        exact->prepare(scene);  // the BVH build is set-up, not part of a frame's time
        return exact;
    }
    if (name == "parallax") return std::make_unique<ParallaxMethod>(shaders, scene);
    if (name == "planar") return std::make_unique<PlanarMethod>(shaders, scene);
    std::string valid;
    for (const MethodInfo& m : reflectionMethods()) valid += std::string(valid.empty() ? "" : ", ") + std::string(m.name);
    throw Error(ErrorKind::Usage, "--method " + std::string(name) + ": unknown method (valid: " + valid + ")");
}

}  // namespace cubetrace
