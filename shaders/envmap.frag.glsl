#version 450 core
// Method `envmap`: the radiance a probe stored in the reflected direction, as if everything
// were infinitely far away. Wrong wherever the reflected object is near: the baseline.
#include "common/shading.glsl"
#include "common/rays.glsl"

layout(binding = 1) uniform sampler2D uPosition;
layout(binding = 2) uniform sampler2D uNormal;
layout(binding = 3) uniform samplerCubeArray uRadiance;   // linear filter
layout(binding = 4) uniform samplerCubeArray uDistance;   // nearest filter: +inf must not blend

uniform int uProbe;
uniform vec3 uProbeCenter;

layout(location = 0) out vec4 outColor;
layout(location = 1) out vec4 outHit;
layout(location = 2) out uvec4 outInfo;  // envmap counts neither fetches nor bytes: x = z = 0

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec4 n = texelFetch(uNormal, px, 0);
    if (n.w < 0.5) discard;  // not a mirror pixel
    vec3 origin, d;
    reflectionRay(texelFetch(uPosition, px, 0).xyz, n.xyz, camera.eye.xyz, origin, d);
    float dist = textureLod(uDistance, vec4(d, float(uProbe)), 0.0).r;
    bool sky = isinf(dist);
    outColor = sky ? vec4(skyRadiance(d), 1.0) : vec4(textureLod(uRadiance, vec4(d, float(uProbe)), 0.0).rgb, 1.0);
    // The point the probe saw in direction d, as if the ray started at the probe centre: what
    // an environment map implicitly assumes, and what the accuracy metrics judge.
    outHit = vec4(sky ? vec3(0.0) : uProbeCenter + d * dist, sky ? STATUS_SKY : STATUS_HIT);
    outInfo = uvec4(0u, packRayInfo(outHit.w, uProbe, 0, -1), 0u, 0u);
}
