#version 450 core
// A host's G-buffer (Renderer::traceHostFrame, docs/embedding.md) into cubetrace's: world
// position from the depth and the camera, the normal faced toward the eye, the mirror flag and
// the mirror's mesh and material, as the G-buffer pass writes them (gbuffer.frag.glsl).
#include "common/scene.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 1) uniform sampler2D uHostDepth;
layout(binding = 2) uniform sampler2D uHostNormal;
layout(binding = 3) uniform usampler2D uHostMirror;  // mesh index + 1 of the mirror, 0 = none
layout(binding = 0, rgba32f) uniform writeonly image2D uPosition;
layout(binding = 1, rgba32f) uniform writeonly image2D uNormal;
layout(binding = 2, rg32ui) uniform writeonly uimage2D uIds;
// The host's normals into world space: identity, or for view-space normals the transpose of the
// view matrix's linear part (normals go to view space by its inverse transpose).
uniform mat3 uWorldFromNormal;
layout(std430, binding = 6) readonly buffer MeshMaterials {
    uint meshMaterials[];  // per mesh of the scene: its material
};

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(uPosition);
    if (px.x >= size.x || px.y >= size.y) return;
    float depth = texelFetch(uHostDepth, px, 0).r;
    if (!(depth < 1.0)) {  // nothing drawn (or a NaN)
        imageStore(uPosition, px, vec4(0.0));
        imageStore(uNormal, px, vec4(0.0));
        imageStore(uIds, px, uvec4(0u));
        return;
    }
    vec2 ndc = (vec2(px) + 0.5) / vec2(size) * 2.0 - 1.0;
    vec4 world = camera.worldFromClip * vec4(ndc, depth * 2.0 - 1.0, 1.0);
    vec3 position = world.xyz / world.w;
    vec3 n = uWorldFromNormal * texelFetch(uHostNormal, px, 0).xyz;
    n = dot(n, n) > 0.0 ? normalize(n) : normalize(camera.eye.xyz - position);
    bool turned = dot(n, camera.eye.xyz - position) < 0.0;
    if (turned) n = -n;
    // A depth texel holds the surface only to its precision: the point may lie a little
    // behind it, and a ray leaving from there meets the mirror it leaves. Two steps of the
    // depth's rounding (a 24-bit depth's, the coarsest format a host is likely to use) toward
    // the eye, taken along the normal, put it on the outside.
    vec4 nearer = camera.worldFromClip * vec4(ndc, (depth - 2.0 / 16777216.0) * 2.0 - 1.0, 1.0);
    position += n * distance(nearer.xyz / nearer.w, position);
    uint mesh = texelFetch(uHostMirror, px, 0).x;
    bool mirror = mesh > 0u && mesh <= uint(meshMaterials.length()) && isMirrorMaterial(meshMaterials[mesh - 1u]);
    imageStore(uPosition, px, vec4(position, 1.0));
    imageStore(uNormal, px, vec4(n, mirror ? (turned ? 2.0 : 1.0) : 0.0));
    imageStore(uIds, px, mirror ? uvec4(mesh, meshMaterials[mesh - 1u], 0u, 0u) : uvec4(0u));
}
