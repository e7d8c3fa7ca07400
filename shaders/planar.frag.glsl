#version 450 core
// Method `planar`, pass 2: a mirror pixel shows what the reflected view saw at the same pixel.
#include "common/shading.glsl"
#include "common/rays.glsl"

layout(binding = 1) uniform sampler2D uPosition;
layout(binding = 2) uniform sampler2D uNormal;
layout(binding = 3) uniform sampler2D uMirroredRadiance;
layout(binding = 4) uniform sampler2D uMirroredPosition;  // w = 1 where the reflected view drew

layout(location = 0) out vec4 outColor;
layout(location = 1) out vec4 outHit;
layout(location = 2) out uvec4 outInfo;  // planar counts no fetches or bytes and uses no probe

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec4 n = texelFetch(uNormal, px, 0);
    if (n.w < 0.5) discard;  // not a mirror pixel
    vec3 origin, d;
    reflectionRay(texelFetch(uPosition, px, 0).xyz, n.xyz, camera.eye.xyz, origin, d);
    vec4 seen = texelFetch(uMirroredPosition, px, 0);
    bool hit = seen.w > 0.5;
    outColor = hit ? vec4(texelFetch(uMirroredRadiance, px, 0).rgb, 1.0) : vec4(skyRadiance(d), 1.0);
    outHit = vec4(hit ? seen.xyz : vec3(0.0), hit ? STATUS_HIT : STATUS_SKY);
    outInfo = uvec4(0u, packRayInfo(outHit.w, -1, 0, -1), 0u, 0u);
}
