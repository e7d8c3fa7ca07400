#version 450 core
// Cubemap tracing, compute path, step 2: trace the compacted rays (same core as the fragment
// path, so both give the same image).
#include "common/reflection_path.glsl"

layout(local_size_x = 64) in;

layout(binding = 1) uniform sampler2D uPosition;
layout(binding = 2) uniform sampler2D uNormal;
layout(binding = 0, rgba16f) uniform writeonly image2D uColor;
layout(binding = 1, rgba32f) uniform writeonly image2D uHit;
layout(binding = 2, rgba32ui) uniform writeonly uimage2D uInfo;
layout(std430, binding = 6) readonly buffer RayList {
    uint rayCount;
    uint dispatch[3];
    uint rayPixels[];
};

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= rayCount) return;
    ivec2 px = ivec2(rayPixels[i] & 0xFFFFu, rayPixels[i] >> 16);
    vec4 n = texelFetch(uNormal, px, 0);
    vec3 origin, dir;
    vec3 p = texelFetch(uPosition, px, 0).xyz;
    reflectionRay(p, n.xyz, camera.eye.xyz, origin, dir);
    PathResult r = tracePath(origin, dir, selfTestSkippable(px, p, n, dir), n.w > 1.5);
    imageStore(uColor, px, vec4(r.color, 1.0));
    imageStore(uHit, px, vec4(r.hit, r.status));
    imageStore(uInfo, px, pathInfo(r));
}
