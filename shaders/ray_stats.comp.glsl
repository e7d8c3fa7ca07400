#version 450 core
// What the frame's rays did, counted on the GPU so a live view (the viewer's panel) reads 40
// bytes instead of the whole G-buffer: mirror pixels, their outcomes, and the texture fetches
// they took. Layout of the counters: src/passes/ray_stats.h (RayCounters).
#include "common/rays.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0) uniform sampler2D uNormal;   // G-buffer normal, w = 1 on mirrors
layout(binding = 1) uniform usampler2D uInfo;    // ReflectionTarget::info
layout(std430, binding = 7) buffer Counters {
    uint mirror, hit, sky, unresolved, fallback, fetchesLow, fetchesHigh, fetchesMax;
    uint layerHits[15];
};

shared uint sFetches, sMax, sMirror;

void main() {
    if (gl_LocalInvocationIndex == 0u) {
        sFetches = 0u;
        sMax = 0u;
        sMirror = 0u;
    }
    barrier();
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (all(lessThan(p, textureSize(uNormal, 0))) && texelFetch(uNormal, p, 0).w > 0.5) {
        uvec2 info = texelFetch(uInfo, p, 0).xy;
        uint status = info.y & 0xFu;
        atomicAdd(sMirror, 1u);
        if (status == 1u) atomicAdd(hit, 1u);
        if (status == 2u) atomicAdd(sky, 1u);
        if (status == 3u) atomicAdd(unresolved, 1u);
        if ((info.y & RAY_INFO_FALLBACK) != 0u) atomicAdd(fallback, 1u);
        uint layer = (info.y >> 17) & 0xFu;
        if (layer != 0u) atomicAdd(layerHits[layer - 1u], 1u);
        atomicAdd(sFetches, info.x);
        atomicMax(sMax, info.x);
    }
    barrier();
    if (gl_LocalInvocationIndex == 0u && sMirror > 0u) {
        atomicAdd(mirror, sMirror);
        atomicMax(fetchesMax, sMax);
        // A 64-bit sum from 32-bit atomics: the carry goes up when the low word wraps.
        uint before = atomicAdd(fetchesLow, sFetches);
        if (before + sFetches < before) atomicAdd(fetchesHigh, 1u);
    }
}
