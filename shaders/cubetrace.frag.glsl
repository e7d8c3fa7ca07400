#version 450 core
// Cubemap tracing, fragment path: a full-screen pass over the mirror mask.
#include "common/reflection_path.glsl"

layout(binding = 1) uniform sampler2D uPosition;
layout(binding = 2) uniform sampler2D uNormal;

// Only mirror pixels get here: the stencil test of the mirror mask runs before the shader.
layout(early_fragment_tests) in;

layout(location = 0) out vec4 outColor;
layout(location = 1) out vec4 outHit;
layout(location = 2) out uvec4 outInfo;

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec4 n = texelFetch(uNormal, px, 0);
    if (n.w < 0.5) discard;  // not a mirror pixel (the mask leaves none): left as cleared
    vec3 origin, dir;
    vec3 p = texelFetch(uPosition, px, 0).xyz;
    reflectionRay(p, n.xyz, camera.eye.xyz, origin, dir);
    PathResult r = tracePath(origin, dir, selfTestSkippable(px, p, n, dir), n.w > 1.5);
    outColor = vec4(r.color, 1.0);
    outHit = vec4(r.hit, r.status);
    outInfo = pathInfo(r);
}
