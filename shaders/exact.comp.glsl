#version 450 core
// Method `exact`: every mirror pixel's reflected ray traced through the BVH of the whole scene
// (common/bvh.glsl), shaded with the one shading formula, mirrors followed up to uBounces.
// The exact GPU answer: a speed peer for cubemap tracing and the fallback for its unresolved
// rays.
#include "common/shading.glsl"
#include "common/rays.glsl"
#include "common/bvh.glsl"
#include "common/surface_textures.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = 1) uniform sampler2D uPosition;
layout(binding = 2) uniform sampler2D uNormal;
layout(binding = 0, rgba16f) uniform writeonly image2D uColor;
layout(binding = 1, rgba32f) uniform writeonly image2D uHit;
layout(binding = 2, rgba32ui) uniform writeonly uimage2D uInfo;

// Mirror surfaces a path may reflect off in total, the G-buffer's own included (>= 1).
uniform int uBounces;

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(px, imageSize(uHit)))) return;
    vec4 n = texelFetch(uNormal, px, 0);
    if (n.w < 0.5) return;  // not a mirror pixel: left as cleared (STATUS_NONE)

    vec3 origin, dir;
    reflectionRay(texelFetch(uPosition, px, 0).xyz, n.xyz, camera.eye.xyz, origin, dir);
    // The compose pass multiplies by the first mirror's reflectance; later mirrors multiply here.
    vec3 throughput = vec3(1.0);
    vec3 color = vec3(0.0);
    vec3 hitPoint = vec3(0.0);
    float status = STATUS_SKY;
    int mirrors = 1;
    uint bytes = 0u;  // read from the BVH buffers, every bounce's traversal and hit
    for (;;) {
        BvhHit h = bvhClosestHit(origin, dir, 3.0e38, bytes);
        if (h.triangle < 0) {
            color = throughput * skyRadiance(dir);
            status = STATUS_SKY;
            hitPoint = dir;  // where the path leaves the scene (glare reads it)
            break;
        }
        BvhSurface s = bvhSurface(h, bytes);
        hitPoint = s.position;
        status = STATUS_HIT;
        // Face the normal toward the arriving ray, as the G-buffer faces it toward the camera:
        // the insides of rooms and single-sided panels shade and reflect like front faces.
        vec3 sn = dot(s.normal, dir) > 0.0 ? -s.normal : s.normal;
        if (isMirrorMaterial(s.material)) {
            // Out of bounces on a mirror: the path ends here, dark, at this hit.
            if (mirrors >= uBounces) {
                color = vec3(0.0);
                break;
            }
            ++mirrors;
            throughput *= materials[s.material].reflectance.rgb;
            // The G-buffer's ray rule (rays.glsl), applied at the mirror hit.
            origin = hitPoint + rayOffset(hitPoint) * sn;
            dir = normalize(reflect(dir, sn));
            continue;
        }
        color = throughput * surfaceShading(materialAlbedo(s.material, surfaceTexel(s.material, s.uv)), sn, s.position, s.material);
        break;
    }
    imageStore(uColor, px, vec4(color, 1.0));
    imageStore(uHit, px, vec4(hitPoint, status));
    // No probe texture fetches to count (x = 0); no probe answered.
    imageStore(uInfo, px, uvec4(0u, packRayInfo(status, -1, mirrors - 1, -1), bytes, 0u));
}
