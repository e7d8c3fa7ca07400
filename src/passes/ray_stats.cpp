#include "passes/ray_stats.h"

#include <array>

#include <cubetrace/error.h>

namespace cubetrace {

namespace {
// std430 layout of Counters in shaders/ray_stats.comp.glsl.
struct RayCounters {
    std::uint32_t mirror, hit, sky, unresolved, fallback, fetchesLow, fetchesHigh, fetchesMax, bytesLow, bytesHigh;
    std::uint32_t layerHits[15];  // rays whose last segment hit probe layer k (packRayInfo: 4 bits)
    std::uint32_t unknownWhy[16];  // rays per PROBE_WHY_* code (4 bits; UnknownReason)
};
constexpr unsigned kSsboCounters = 7;
}  // namespace

RayStatsPass::RayStatsPass(const gl::ShaderSources& shaders)
    : program_(gl::buildProgram(shaders, {.label = "ray stats", .stages = {"ray_stats.comp.glsl"}})),
      counters_("ray stats counters", sizeof(RayCounters)) {}

RayCounts RayStatsPass::run(const GBuffer& gbuffer, const ReflectionTarget& reflection, bool countsBytes) {
    CT_CHECK(gbuffer.width == reflection.width && gbuffer.height == reflection.height) << "ray stats: size mismatch";
    const RayCounters zero{};
    counters_.upload(&zero, sizeof zero);
    glUseProgram(program_.id());
    glBindTextureUnit(0, gbuffer.normal.id());
    glBindTextureUnit(1, reflection.info.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kSsboCounters, counters_.id());
    glDispatchCompute(GLuint((gbuffer.width + 7) / 8), GLuint((gbuffer.height + 7) / 8), 1);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    RayCounters c{};
    counters_.download(&c, sizeof c);
    RayCounts out{.mirror = c.mirror,
                  .hit = c.hit,
                  .sky = c.sky,
                  .unresolved = c.unresolved,
                  .fallback = c.fallback,
                  .fetches = (std::uint64_t(c.fetchesHigh) << 32) | c.fetchesLow,
                  .fetchesMax = c.fetchesMax,
                  .bytes = std::nullopt,
                  .layerHits = {}};
    if (countsBytes) out.bytes = (std::uint64_t(c.bytesHigh) << 32) | c.bytesLow;
    // Up to the deepest layer that answered anything (empty for methods without probes; the
    // renderer pads it to the set's layers).
    int used = 0;
    for (int k = 0; k < 15; ++k)
        if (c.layerHits[k] != 0) used = k + 1;
    out.layerHits.assign(c.layerHits, c.layerHits + used);
    for (int k = 1; k < kUnknownReasons; ++k) out.unknownReasons[std::size_t(k)] = c.unknownWhy[k];
    return out;
}

}  // namespace cubetrace
