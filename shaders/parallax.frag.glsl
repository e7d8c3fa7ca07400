#version 450 core
// Method `parallax` (Lagarde & Zanuttini 2012): intersect the reflected ray with the proxy box
// from the inside and look the probe up toward that point, so that a surface lying on the box
// is found where it really is. Everything off the box is still seen from the wrong place.
#include "common/shading.glsl"
#include "common/rays.glsl"

layout(binding = 1) uniform sampler2D uPosition;
layout(binding = 2) uniform sampler2D uNormal;
layout(binding = 3) uniform samplerCubeArray uRadiance;   // linear filter
layout(binding = 4) uniform samplerCubeArray uDistance;   // nearest filter: +inf must not blend

uniform int uProbe;
uniform vec3 uProbeCenter;
uniform vec3 uBoxMin;
uniform vec3 uBoxMax;

layout(location = 0) out vec4 outColor;
layout(location = 1) out vec4 outHit;
layout(location = 2) out uvec4 outInfo;  // parallax counts neither fetches nor bytes: x = z = 0

// Ray parameter where origin + t * dir leaves the box: the nearest of the three exit planes.
// An axis the ray does not move along never limits it (no division by zero).
float boxExit(vec3 origin, vec3 dir) {
    float t = 3.4e38;
    for (int a = 0; a < 3; ++a) {
        if (dir[a] > 0.0) t = min(t, (uBoxMax[a] - origin[a]) / dir[a]);
        else if (dir[a] < 0.0) t = min(t, (uBoxMin[a] - origin[a]) / dir[a]);
    }
    return t;
}

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec4 n = texelFetch(uNormal, px, 0);
    if (n.w < 0.5) discard;  // not a mirror pixel
    vec3 origin, d;
    reflectionRay(texelFetch(uPosition, px, 0).xyz, n.xyz, camera.eye.xyz, origin, d);
    // An origin outside a given box (t <= 0), or a box hit at the probe centre, has no
    // corrected direction: fall back to the ray's own, as an environment map would.
    float t = boxExit(origin, d);
    vec3 toBox = origin + max(t, 0.0) * d - uProbeCenter;
    vec3 l = (t > 0.0 && dot(toBox, toBox) > 1e-12) ? normalize(toBox) : d;
    float dist = textureLod(uDistance, vec4(l, float(uProbe)), 0.0).r;
    bool sky = isinf(dist);
    // Sky radiance depends on the direction only: the ray's own direction is the right one.
    outColor = sky ? vec4(skyRadiance(d), 1.0) : vec4(textureLod(uRadiance, vec4(l, float(uProbe)), 0.0).rgb, 1.0);
    // The surface the probe saw toward the box point: what the method shows, and what the
    // accuracy metrics judge.
    outHit = vec4(sky ? vec3(0.0) : uProbeCenter + l * dist, sky ? STATUS_SKY : STATUS_HIT);
    outInfo = uvec4(0u, packRayInfo(outHit.w, uProbe, 0, -1), 0u, 0u);
}
