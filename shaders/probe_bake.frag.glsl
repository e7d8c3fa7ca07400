#version 450 core
#include "common/shading.glsl"

in vec3 vPosition;
in vec3 vNormal;
in vec2 vUv;

uniform vec3 uProbeCenter;
uniform uint uMaterial;
layout(binding = BINDING_TEX_BASE_COLOR) uniform sampler2D uBaseColor;

layout(location = 0) out vec4 outRadiance;  // shaded, view-independent radiance
layout(location = 1) out float outDistance; // true distance |P - C| (the clear value +inf is sky)
layout(location = 2) out vec4 outNormal;    // xyz unit normal facing the probe, w = material index

void main() {
    vec3 n = normalize(vNormal);
    vec3 toCenter = uProbeCenter - vPosition;
    if (dot(n, toCenter) < 0.0) n = -n;
    // Level 0, bilinear: what the CPU reference samples (src/reference/shading.h), since a
    // reflected ray has no screen footprint to choose a mip level by.
    vec3 albedo = materialAlbedo(uMaterial, textureLod(uBaseColor, vUv, 0.0));
    outRadiance = vec4(shadeSurface(albedo, n), 1.0);
    outDistance = length(toCenter);
    outNormal = vec4(n, float(uMaterial));
}
