// The one shading formula of cubetrace. Probes, the compose pass and the CPU reference
// (src/reference/shading.cpp, its C++ twin, kept equal by a test) all use it, through
// surfaceShading() below unless a host gave its own (common/surface_shading.glsl):
//
//   radiance = albedo * (ambient + lightColor * max(0, dot(n, -lightDirection)))
//
// Lambert with one directional light plus a constant ambient term, no shadows: it depends on
// the surface point only, never on the viewer, so a probe's stored radiance is exactly what
// a reflected ray would see there. Sky radiance depends on the direction only.
#include "common/scene.glsl"

vec3 shadeSurface(vec3 albedo, vec3 n) {
    float lambert = max(0.0, dot(n, -lighting.lightDirection.xyz));
    return albedo * (lighting.ambientColor.rgb + lighting.lightColor.rgb * lambert);
}

// A smooth gradient: horizon to zenith above, a dark ground colour below.
vec3 skyRadiance(vec3 dir) {
    float y = dir.y / max(length(dir), 1e-20);
    if (y >= 0.0) return mix(lighting.skyHorizon.rgb, lighting.skyZenith.rgb, sqrt(y));
    return mix(lighting.skyHorizon.rgb, lighting.skyGround.rgb, min(1.0, -y * 4.0));
}

// Albedo of a material at a texture coordinate (texture sampled by the caller's sampler).
vec3 materialAlbedo(uint id, vec4 texel) {
    vec3 base = materials[id].baseColor.rgb;
    return materials[id].info.x != 0 ? base * texel.rgb : base;
}

// Linear RGB to the sRGB transfer function (IEC 61966-2-1), per channel.
vec3 linearToSrgb(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

// The shading every pass calls, surfaceShading(): cubetrace's formula above unless the host
// gave its own (RenderOptions::surfaceShading replaces the text of that file).
#include "common/surface_shading.glsl"
