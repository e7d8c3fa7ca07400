#version 450 core
// Method `envmap`: the radiance a probe stored in the reflected direction, as if everything
// were infinitely far away. Wrong wherever the reflected object is near: the baseline.
#include "common/shading.glsl"

layout(binding = 1) uniform sampler2D uPosition;
layout(binding = 2) uniform sampler2D uNormal;
layout(binding = 3) uniform samplerCubeArray uRadiance;   // linear filter
layout(binding = 4) uniform samplerCubeArray uDistance;   // nearest filter: +inf must not blend

uniform int uProbe;

layout(location = 0) out vec4 outColor;

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec4 n = texelFetch(uNormal, px, 0);
    if (n.w < 0.5) discard;  // not a mirror pixel
    vec3 p = texelFetch(uPosition, px, 0).xyz;
    vec3 d = reflect(normalize(p - camera.eye.xyz), n.xyz);
    float dist = textureLod(uDistance, vec4(d, float(uProbe)), 0.0).r;
    outColor = isinf(dist) ? vec4(skyRadiance(d), 1.0) : vec4(textureLod(uRadiance, vec4(d, float(uProbe)), 0.0).rgb, 1.0);
}
