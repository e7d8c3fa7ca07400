#version 450 core
// Final image: direct shading where the surface is diffuse, reflectance times the reflection
// where it is a mirror, the sky where nothing was drawn. Output in sRGB.
#include "common/shading.glsl"

layout(binding = 1) uniform sampler2D uPosition;
layout(binding = 2) uniform sampler2D uNormal;
layout(binding = 3) uniform sampler2D uAlbedo;
layout(binding = 4) uniform usampler2D uIds;
layout(binding = 5) uniform sampler2D uReflection;

layout(location = 0) out vec4 outColor;

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    uvec2 ids = texelFetch(uIds, px, 0).xy;
    vec3 color;
    if (ids.x == 0u) {
        // Background: the sky along the camera ray through this pixel.
        vec2 ndc = (vec2(px) + 0.5) / camera.viewport.xy * 2.0 - 1.0;
        vec4 far = camera.worldFromClip * vec4(ndc, 1.0, 1.0);
        color = skyRadiance(far.xyz / far.w - camera.eye.xyz);
    } else if (isMirrorMaterial(ids.y)) {
        color = materials[ids.y].reflectance.rgb * texelFetch(uReflection, px, 0).rgb;
    } else {
        color = surfaceShading(texelFetch(uAlbedo, px, 0).rgb, texelFetch(uNormal, px, 0).xyz, texelFetch(uPosition, px, 0).xyz, ids.y);
    }
    outColor = vec4(linearToSrgb(color), 1.0);
}
