#version 450 core
// One depth layer of a probe (depth peeling): layer 0 is the nearest surface along each
// texel's direction; layer k > 0 the nearest one behind layer k - 1, whose surface texel the
// pass reads back (uPrevious, a view of layer k - 1's slices of the same texture) — the same
// fragment of the same triangle computes the same distance in every pass, so "not farther
// than the layer before" drops exactly what that layer holds.
//
// Layer 0 is built with PROBE_BAKE_NEAREST: it discards nothing, so the depth test runs before
// the shader and only the fragments nearer than any drawn so far are shaded. A shader that
// may discard keeps its depth test until after it has run, on a GPU and in llvmpipe alike, and
// every fragment of every mesh would be shaded.
#include "common/shading.glsl"
#include "common/probe_texel.glsl"

#ifdef PROBE_BAKE_NEAREST
layout(early_fragment_tests) in;
#endif

in vec3 vPosition;
in vec3 vNormal;
in vec2 vUv;
flat in int vSlice;

uniform vec3 uProbeCenter;
uniform uint uMaterial;
uniform int uLayer;
layout(binding = BINDING_TEX_BASE_COLOR) uniform sampler2D uBaseColor;
layout(binding = 1) uniform usampler2DArray uPrevious;  // layer k - 1's surface texels (6 p + f)

layout(location = 0) out vec4 outRadiance;  // shaded, view-independent radiance; a = material
layout(location = 1) out uvec2 outSurface;  // common/probe_texel.glsl
layout(location = 2) out float outDistance; // layer 0's distance (the R32F cube map; unused deeper)

void main() {
    vec3 toCenter = uProbeCenter - vPosition;
    float dist = length(toCenter);
    uvec2 previous = uvec2(0u);
#ifndef PROBE_BAKE_NEAREST
    previous = texelFetch(uPrevious, ivec3(ivec2(gl_FragCoord.xy), vSlice), 0).xy;
    if (dist <= probeDistance(previous.x)) discard;
#endif
    vec3 own = normalize(vNormal);
    // Facing from the triangle's own plane, oriented like its shading normal: interpolated
    // normals turn toward C near a smooth solid's silhouette even on its back side, and the
    // facing bit is what tells a solid's inside from free space.
    vec3 geometric = cross(dFdx(vPosition), dFdy(vPosition));
    if (dot(geometric, own) < 0.0) geometric = -geometric;
    bool backFacing = dot(geometric, toCenter) < 0.0;
    vec3 shading = backFacing ? -own : own;  // facing C
    // The plane the trace reconstructs is the triangle's own: that is the surface a ray meets
    // (and the exact reference intersects). An interpolated normal tilts the plane by the angle
    // between vertex normals, and on a coarse mesh seen at a grazing angle that moves the
    // crossing by many times the 1 % a hit is measured to (GLtron's light cycle: 0.84 % false
    // hits with it, 0.45 % without; docs/tracing.md). A mirror keeps its shading normal: with
    // --self probe the walk bounces off it.
    vec3 n = isMirrorMaterial(uMaterial) ? shading : (backFacing ? -1.0 : 1.0) * normalize(geometric);
    // Level 0, bilinear: what the CPU reference samples (src/reference/shading.h), since a
    // reflected ray has no screen footprint to choose a mip level by.
    vec3 albedo = materialAlbedo(uMaterial, textureLod(uBaseColor, vUv, 0.0));
    // Rays meet layer 0 from C's side (C is in free space). Deeper surfaces are met from their
    // outside: a back face behind a front face is the far side of a solid, lit as the mesh's
    // own normal says, and a front face's own normal faces C anyway.
    outRadiance = vec4(surfaceShading(albedo, uLayer == 0 ? shading : own, vPosition, uMaterial), float(uMaterial));
    // A back face right behind a front face: the interval in front of this layer is solid.
    bool solidInFront = backFacing && uLayer > 0 && (previous.y & PROBE_TEXEL_BACK) == 0u;
    outSurface = uvec2(floatBitsToUint(dist) | (solidInFront ? PROBE_TEXEL_SOLID_IN_FRONT : 0u),
                       packProbeNormal(n, backFacing, isMirrorMaterial(uMaterial)));
    outDistance = dist;
}
