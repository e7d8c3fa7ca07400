// Counts what a frame's rays did, on the GPU: mirror pixels, hits, sky, unresolved, exact
// fallbacks, texture fetches (sum and maximum), bytes read (sum) and hits per probe layer. One
// small dispatch and a 100-byte read, so stats can be had every frame (the viewer's live panel)
// without reading the G-buffer back.
#pragma once

#include <cstdint>

#include <cubetrace/renderer.h>

#include "gl/objects.h"
#include "gl/shader.h"
#include "passes/reflection_target.h"
#include "passes/gbuffer.h"

namespace cubetrace {

class RayStatsPass {
public:
    explicit RayStatsPass(const gl::ShaderSources& shaders);
    /// Counts the frame in `gbuffer` and `reflection` (the same size) and reads the result;
    /// RayCounts::bytes only with `countsBytes` (the method counted them: ReflectionMethod).
    RayCounts run(const GBuffer& gbuffer, const ReflectionTarget& reflection, bool countsBytes);

private:
    gl::Program program_;
    gl::Buffer counters_;
};

}  // namespace cubetrace
