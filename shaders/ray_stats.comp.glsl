#version 450 core
// What the frame's rays did, counted on the GPU so a live view (the viewer's panel) reads 100
// bytes instead of the whole G-buffer: mirror pixels, their outcomes, the texture fetches they
// took and the bytes they read. Layout of the counters: src/passes/ray_stats.cpp (RayCounters).
#include "common/rays.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0) uniform sampler2D uNormal;   // G-buffer normal, w = 1 on mirrors
layout(binding = 1) uniform usampler2D uInfo;    // ReflectionTarget::info
layout(std430, binding = 7) buffer Counters {
    uint mirror, hit, sky, unresolved, fallback, fetchesLow, fetchesHigh, fetchesMax, bytesLow, bytesHigh;
    uint layerHits[15];
    uint unknownWhy[16];  // per PROBE_WHY_* code (ReflectionTarget::info.y bits 21-24)
};

shared uint sFetches, sMax, sMirror, sBytesLow, sBytesHigh;

void main() {
    if (gl_LocalInvocationIndex == 0u) {
        sFetches = 0u;
        sMax = 0u;
        sMirror = 0u;
        sBytesLow = 0u;
        sBytesHigh = 0u;
    }
    barrier();
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (all(lessThan(p, textureSize(uNormal, 0))) && texelFetch(uNormal, p, 0).w > 0.5) {
        uvec3 info = texelFetch(uInfo, p, 0).xyz;
        uint status = info.y & 0xFu;
        atomicAdd(sMirror, 1u);
        if (status == 1u) atomicAdd(hit, 1u);
        if (status == 2u) atomicAdd(sky, 1u);
        if (status == 3u) atomicAdd(unresolved, 1u);
        if ((info.y & RAY_INFO_FALLBACK) != 0u) atomicAdd(fallback, 1u);
        uint layer = (info.y >> 17) & 0xFu;
        if (layer != 0u) atomicAdd(layerHits[layer - 1u], 1u);
        uint why = (info.y >> RAY_INFO_WHY_SHIFT) & 0xFu;
        if (why != 0u) atomicAdd(unknownWhy[why], 1u);
        atomicAdd(sFetches, info.x);
        atomicMax(sMax, info.x);
        // A group's 64 rays can read more than 2^32 bytes together (a BVH walk on a large
        // model): carried here too.
        uint before = atomicAdd(sBytesLow, info.z);
        if (before + info.z < before) atomicAdd(sBytesHigh, 1u);
    }
    barrier();
    if (gl_LocalInvocationIndex == 0u && sMirror > 0u) {
        atomicAdd(mirror, sMirror);
        atomicMax(fetchesMax, sMax);
        // A 64-bit sum from 32-bit atomics: the carry goes up when the low word wraps.
        uint before = atomicAdd(fetchesLow, sFetches);
        if (before + sFetches < before) atomicAdd(fetchesHigh, 1u);
        before = atomicAdd(bytesLow, sBytesLow);
        if (before + sBytesLow < before) atomicAdd(bytesHigh, 1u);
        atomicAdd(bytesHigh, sBytesHigh);
    }
}
