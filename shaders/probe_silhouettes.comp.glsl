#version 450 core
// The silhouettes of layer 0 on their empty side, to a quarter texel (common/probe_texel.glsl,
// bits 2-31 of an empty texel's y, and in x the least depth of its flagged neighbours' planes
// that the min/max hierarchy takes for it). Run after the bake, on layer 0 of the faces just
// baked.
//
// The rasterizer sampled each texel at its centre: where a texel sees sky but a neighbour in
// the face holds a surface, that surface's true edge runs somewhere between the two centres.
// A ray that crosses the neighbour's plane in the half of the empty texel toward it may or may
// not have met the surface there (the walk's besideSurface rule), and a hit on the
// neighbour's own half toward the empty texel may lie past the edge (onSilhouette). Left at
// that, the walk calls all those rays unknown: a band a texel wide along every silhouette
// against the sky, a line of unresolved pixels wherever such an edge is reflected.
//
// This pass flags each such empty texel (a bit per neighbour) and casts exact rays from C
// through 4 x 4 sub-sample directions of it (the half toward each flagged neighbour: two rows
// of four), through the scene's BVH, the meshes the probe leaves out skipped. A sub-sample is
// covered where the ray meets a surface on a flagged neighbour's plane (within the walk's
// continuity tolerance of that plane's depth: only that short stretch of the ray is traced),
// free where it does not. The walk then decides from the sub-samples around the point where
// the ray crosses (coverAt): a hit where all are covered, free space where none is, unknown
// only between a covered and a free one.
//
// The same sub-sample rays, traced from just short of the nearest flagged neighbour's plane to
// twice the farthest one's depth (HIDDEN_REACH), also find surfaces that lie on no flagged
// neighbour's plane: ones the rasterizer missed at every texel centre around (the
// far part of a surface seen nearly edge-on that recedes past its neighbour's edge, a part
// thinner than a texel). Their least distance goes into the texel (bits 6-15); a ray through
// the texel that gets that far may meet them, and is unknown (the walk's hidden rule). On
// GLtron's light cycle the rear wheel's rim, seen edge-on from a probe above it, was such a
// surface: 36 rays that hit it went past, to the chassis behind.
#include "common/scene.glsl"

// Meshes the probes leave out are skipped: with --self exact every mirror (the bake leaves
// them out, the trace meets them exactly), otherwise none (a mirror a probe sits inside would
// have to lie on a neighbour's plane to count).
uniform bool uSkipMirrors;
#define BVH_SKIP_TRIANGLE(tri) (uSkipMirrors && isMirrorMaterial((tri).material))
// Whether the short stretch holds a surface, not which; the hidden test wants the nearest.
bool bvhAnyHit = true;
#define BVH_ANY_HIT bvhAnyHit
#include "common/bvh.glsl"
#include "common/probe_trace.glsl"

// Three steps, one program each (SILHOUETTE_STEP), so that the exact rays run in full
// workgroups: a software rasterizer runs a SIMD batch of invocations together, and along a
// vertical edge one texel in eight is flagged.
//   0  per texel of the faces just baked: flag the empty texels beside a surface (y = the
//      flags) and append them to a list; past the list's capacity, sample them right there;
//   1  the indirect dispatch size of step 2;
//   2  per listed texel and sub-sample, one invocation: cast its ray; y = the flags and the
//      covered sub-samples.
#ifndef SILHOUETTE_STEP
#error "probe_silhouettes.comp.glsl needs SILHOUETTE_STEP (0, 1 or 2)"
#endif

// The same texels as uProbeSurface; only empty texels are written, and of them only y, which
// no other invocation of a step reads (what a step reads of an empty neighbour is its
// distance; step 2 reads the flags step 0 wrote).
layout(binding = 1, rg32ui) uniform writeonly uimage2DArray uSurfaceFlags;
layout(std430, binding = 6) readonly buffer Slices {
    uint slices[];  // per workgroup layer z of step 0: the layer-0 slice 6 p + f it refines
};
layout(std430, binding = 7) coherent buffer Flagged {
    uint flaggedCount;  // texels appended (may exceed uFlaggedCapacity: those were sampled in step 0)
    uint dispatch[3];   // step 2's indirect dispatch size, written by step 1
    uvec2 flagged[];    // slice, texel x | y << 16
};
uniform uint uFlaggedCapacity;
#ifndef HIDDEN_REACH
#define HIDDEN_REACH 2.0
#endif
#define TEXELS_PER_GROUP 4u  // step 2: 4 texels x 16 sub-samples

// Unit direction through sub-sample s = a + 4 b of texel t of face f: ((a + 0.5) / 4, (b + 0.5) / 4).
vec3 subSampleDirection(int f, ivec2 t, int s) {
    vec2 sc = (vec2(t) + (vec2(s & 3, s >> 2) + 0.5) * 0.25) / float(uProbeSize) * 2.0 - 1.0;
    return normalize(faceM(f) + sc.x * faceS(f) + sc.y * faceT(f));
}

// Whether the walk reads sub-sample s of a texel with these flags: rows 0 and 1 toward a
// flagged neighbour.
bool wantedSample(uint beside, int s) {
    uint wanted = 0u;
    for (int k = 0; k < 4; ++k)
        if ((beside & (1u << uint(k))) != 0u)
            for (int i = 0; i < 8; ++i) wanted |= coverBit(besideStep(k), i >> 2, i & 3);
    return (wanted & (1u << (PROBE_TEXEL_COVER_SHIFT + uint(s)))) != 0u;
}

// Sub-sample s of flagged texel t, where the walk reads it (wantedSample): one exact ray from C
// through it (the meshes the probe leaves out skipped), from just before the nearest flagged
// neighbour's plane to HIDDEN_REACH times the farthest one's depth there.
//  - bit: its cover bit where the ray meets a surface on a flagged neighbour's plane (within the
//    walk's continuity tolerance of the plane's depth); else 0;
//  - hidden: the distance of the first surface it meets, where that lies on no such plane (a
//    surface no texel centre around holds there); +inf where it meets none, or one on a plane.
void sampleAt(int slice, ivec2 t, uint beside, int s, out uint bit, out float hidden) {
    bit = 0u;
    hidden = T_INF;
    if (!wantedSample(beside, s)) return;
    int probe = slice / 6, f = slice % 6;
    vec3 w = subSampleDirection(f, t, s);
    vec3 center = probes[probe].center.xyz;
    uint ignored = 0u;
    float depths[4];
    float from = T_INF, reach = 0.0;
    for (int k = 0; k < 4; ++k) {
        depths[k] = (beside & (1u << uint(k))) != 0u ? planeDepth(fetchLayer(probe, 0, f, t + besideStep(k), ignored), w) : T_INF;
        if (depths[k] < T_INF) {
            from = min(from, depths[k] * (1.0 - PROBE_CONTINUITY));
            reach = max(reach, depths[k]);
        }
    }
    if (from >= T_INF) return;
    bvhAnyHit = false;
    BvhHit first = bvhClosestHitFrom(0, center + from * w, w, HIDDEN_REACH * reach - from, ignored);
    bvhAnyHit = true;
    float h = first.triangle >= 0 ? from + first.t : T_INF;
    bool onPlane = false;  // the first hit lies on a flagged neighbour's plane
    for (int k = 0; k < 4; ++k) {
        if (depths[k] >= T_INF) continue;
        float lo = depths[k] * (1.0 - PROBE_CONTINUITY), hi = depths[k] * (1.0 + PROBE_CONTINUITY);
        bool covered = h >= lo && h <= hi;
        onPlane = onPlane || covered;
        // A nearer surface hid this plane's stretch from the first hit: look there on its own.
        if (!covered && h < lo) covered = bvhClosestHitFrom(0, center + lo * w, w, hi - lo, ignored).triangle >= 0;
        if (covered) bit = 1u << (PROBE_TEXEL_COVER_SHIFT + uint(s));
    }
    if (!onPlane) hidden = h;
}

// The least depth flagged neighbour k's plane reaches over the half of texel t toward it
// (+inf where k is not flagged): the least over k is what the min/max hierarchy takes for the
// texel, computed once here rather than for every texel there.
float besideDepth(int slice, ivec2 t, uint beside, int k) {
    if ((beside & (1u << uint(k))) == 0u) return T_INF;
    int f = slice % 6;
    ivec2 n = t + besideStep(k);
    return planeBounds(imageLoad(uProbeSurface, ivec3(n, slice)).xy, n, t, mat3(faceM(f), faceS(f), faceT(f))).x;
}

void store(int slice, ivec2 t, uint beside, uint cover, float hidden, float depth) {
    imageStore(uSurfaceFlags, ivec3(t, slice),
               uvec4(probeBesideCode(depth), (beside << PROBE_TEXEL_BESIDE_SHIFT) | probeHiddenCode(hidden) | cover, 0u, 0u));
}

#if SILHOUETTE_STEP == 0
// 4 x 4 texels an invocation, which of them hold a surface as bits (a + 4 b at base + (a, b)),
// and of the texels around the block only those beside an empty one loaded: sky-wide regions
// cost two loads a texel, not five. A software rasterizer pays per invocation more than per load.
layout(local_size_x = 8, local_size_y = 8) in;

bool surfaceAt(int slice, ivec2 t) { return !isinf(probeDistance(imageLoad(uProbeSurface, ivec3(t, slice)).x)); }

void main() {
    int slice = int(slices[gl_WorkGroupID.z]);
    int N = uProbeSize;
    ivec2 base = 4 * ivec2(gl_GlobalInvocationID.xy);
    uint inside = 0u, surface = 0u;
    for (int i = 0; i < 16; ++i) {
        ivec2 t = base + ivec2(i & 3, i >> 2);
        if (t.x >= N || t.y >= N) continue;
        inside |= 1u << uint(i);
        if (surfaceAt(slice, t)) surface |= 1u << uint(i);
    }
    uint empty = inside & ~surface;
    if (empty == 0u) return;
    // Around the block, bit 4 k + r: side k (besideStep(k) from the block's edge texels), r along it.
    uint around = 0u;
    for (int k = 0; k < 4; ++k)
        for (int r = 0; r < 4; ++r) {
            ivec2 q = besideStep(k);
            ivec2 edge = q.x > 0 ? ivec2(3, r) : q.x < 0 ? ivec2(0, r) : q.y > 0 ? ivec2(r, 3) : ivec2(r, 0);
            ivec2 n = base + edge + q;
            if ((empty & (1u << uint(edge.x + 4 * edge.y))) == 0u || n.x < 0 || n.y < 0 || n.x >= N || n.y >= N) continue;
            if (surfaceAt(slice, n)) around |= 1u << uint(4 * k + r);
        }
    for (int i = 0; i < 16; ++i) {
        if ((empty & (1u << uint(i))) == 0u) continue;
        ivec2 c = ivec2(i & 3, i >> 2);
        uint beside = 0u;
        for (int k = 0; k < 4; ++k) {
            ivec2 n = c + besideStep(k);
            bool inBlock = n.x >= 0 && n.y >= 0 && n.x < 4 && n.y < 4;
            bool held = inBlock ? (surface & (1u << uint(n.x + 4 * n.y))) != 0u
                                : (around & (1u << uint(4 * k + (besideStep(k).x != 0 ? c.y : c.x)))) != 0u;
            if (held) beside |= 1u << uint(k);
        }
        if (beside == 0u) continue;
        ivec2 t = base + c;
        uint slot = atomicAdd(flaggedCount, 1u);
        uint cover = 0u;
        float hidden = T_INF, depth = T_INF;
        if (slot < uFlaggedCapacity) {
            flagged[slot] = uvec2(uint(slice), uint(t.x) | (uint(t.y) << 16));
        } else {
            for (int s = 0; s < 16; ++s) {
                uint bit;
                float h;
                sampleAt(slice, t, beside, s, bit, h);
                cover |= bit;
                hidden = min(hidden, h);
            }
            // Over the flagged neighbours only: a loop no lane of a SIMD batch is in costs a
            // software rasterizer nothing, an if's body it runs for every lane.
            for (uint bits = beside; bits != 0u; bits &= bits - 1u) depth = min(depth, besideDepth(slice, t, beside, findLSB(bits)));
        }
        store(slice, t, beside, cover, hidden, depth);
    }
}
#elif SILHOUETTE_STEP == 1
layout(local_size_x = 1) in;
void main() {
    dispatch[0] = (min(flaggedCount, uFlaggedCapacity) + TEXELS_PER_GROUP - 1u) / TEXELS_PER_GROUP;
    dispatch[1] = 1u;
    dispatch[2] = 1u;
}
#else
layout(local_size_x = 64) in;
shared uint sCover[TEXELS_PER_GROUP];
shared uint sHidden[TEXELS_PER_GROUP];  // float bits: a positive float orders as its bits
shared uint sDepth[TEXELS_PER_GROUP];   // the same: the least of the flagged neighbours' plane depths
void main() {
    uint local = gl_LocalInvocationID.x >> 4;
    int s = int(gl_LocalInvocationID.x & 15u);
    uint entry = gl_WorkGroupID.x * TEXELS_PER_GROUP + local;
    bool valid = entry < min(flaggedCount, uFlaggedCapacity);
    if (s == 0) {
        sCover[local] = 0u;
        sHidden[local] = floatBitsToUint(T_INF);
        sDepth[local] = floatBitsToUint(T_INF);
    }
    barrier();
    uvec2 e = valid ? flagged[entry] : uvec2(0u);
    int slice = int(e.x);
    ivec2 t = ivec2(e.y & 0xFFFFu, e.y >> 16);
    uvec2 v = valid ? imageLoad(uProbeSurface, ivec3(t, slice)).xy : uvec2(0u);
    uint beside = (v.y & PROBE_TEXEL_BESIDE_SURFACE) >> PROBE_TEXEL_BESIDE_SHIFT;
    if (valid) {
        uint bit;
        float h;
        sampleAt(slice, t, beside, s, bit, h);
        atomicOr(sCover[local], bit);
        atomicMin(sHidden[local], floatBitsToUint(h));
        // Sub-samples 0-3 take one flagged neighbour's plane each, in a loop that lanes with
        // none skip (an if's body every lane of a SIMD batch would run).
        for (uint bits = s < 4 ? beside & (1u << uint(s)) : 0u; bits != 0u; bits = 0u)
            atomicMin(sDepth[local], floatBitsToUint(max(besideDepth(slice, t, beside, s), 0.0)));
    }
    barrier();
    if (valid && s == 0) store(slice, t, beside, sCover[local], uintBitsToFloat(sHidden[local]), uintBitsToFloat(sDepth[local]));
}
#endif
