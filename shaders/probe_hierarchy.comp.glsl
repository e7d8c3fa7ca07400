#version 450 core
// The min/max distance hierarchy of every stale probe face, all its layers, in one dispatch.
//
// Per cell of 2^l x 2^l texels (l >= 1) and layer: the range of distances from C that the
// finest test's surface reconstruction (each texel's plane) takes anywhere inside the cell's
// pyramid. Conservative by construction (the test checks it against brute force). An empty
// texel of layer 0 beside a surface (flagged PROBE_TEXEL_BESIDE_SURFACE by the silhouette
// pass, probe_silhouettes.comp.glsl, which runs first) counts with the least depth its
// flagged neighbours' planes reach inside it (stored in it by that pass), the planes the
// walk's besideSurface rule tests there, or the distance of a surface its sub-samples met off
// those planes (the hidden rule), whichever is less; cells with neither hold (+inf, +inf):
// they never stop a ray in front of the layer.
// What a cell of slice (layer) j stores is what the walk in interval j (behind layer j - 1, in
// front of layer j) asks of it, in one fetch: x = layer j's min, y = layer j - 1's max (0 for
// layer 0), negated where interval j is solid in some texel (a back face right behind a front
// face): the walk may not skip through such a cell. Layer j's own max serves interval j + 1,
// in the next slice.
//
// Each cell also holds layer j's plane bound (common/probe_trace.glsl, combinePlanes): where
// every surface of the layer in the cell has the same packed normal, the least offset of their
// planes along it, which lets the walk skip a flat surface it grazes.
//
// Level 0 (one texel) is never stored: the walk's finest step reads the texel itself. Each
// invocation bounds its 8 x 8 texels straight from the bake's output, layer after layer (it
// keeps the previous layer's level-1 maxima), and reduces them to levels 1 to 3 in registers,
// a workgroup of 8 x 8 reduces its 64 x 64 texels on to level 6 in shared memory, and the last
// workgroup of a face to finish (a counter per face) builds the levels above from the level-6
// cells all of them wrote. Few invocations and barriers per texel: what a software rasterizer
// pays most for (8 x 8 texels an invocation instead of 4 x 4: a fifth less time on llvmpipe);
// a GPU does not mind, and a 512² face still gets 4096 invocations.
// Layout: one atlas per slice (common/probe_trace.glsl, hierarchyCell).
#include "common/probe_trace.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, rgba32ui) coherent uniform uimage2DArray uHierarchy;
layout(std430, binding = 6) readonly buffer Faces {
    uint faces[];  // per workgroup layer z: the probe face 6 p + f it builds, every layer
};
layout(std430, binding = 7) coherent buffer Done {
    uint done[];  // per z: workgroups finished (zeroed before the dispatch)
};
uniform int uLevels;  // log2(N) + 1, level 0 included

// A cell while it is reduced: (layer j's min, layer j's max, layer j - 1's max, 1 where
// interval j is solid in some texel, else 0).
shared vec4 sCells[8][8];
shared uvec2 sPlanes[8][8];  // and its plane bound (combinePlanes)
shared bool sLast;
shared uint sSurfaces;  // bit j: some texel of the workgroup's block holds a surface on layer j

const vec4 kNone = vec4(T_INF, 0.0, 0.0, 0.0);  // identity of the reduction (outside the face)
const uvec2 kAnyPlane = uvec2(PROBE_PLANE_ANY, 0u);

vec4 combine(vec4 a, vec4 b) { return vec4(min(a.x, b.x), max(a.yzw, b.yzw)); }

// The stored form of a cell; the solid flag is the sign, kept where the max is 0.
void put(ivec2 c, int level, int slice, vec4 b, uvec2 plane) {
    vec2 mm = vec2(b.x, b.w > 0.0 ? -max(b.z, 1e-30) : b.z);
    imageStore(uHierarchy, ivec3(hierarchyCell(c, level), slice), uvec4(floatBitsToUint(mm), plane.y, plane.x));
}

// The reduction of stored cells (levels above a workgroup's).
uvec4 combineStored(uvec4 a, uvec4 b) {
    vec2 fa = uintBitsToFloat(a.xy), fb = uintBitsToFloat(b.xy);
    float mx = max(abs(fa.y), abs(fb.y));
    vec2 mm = vec2(min(fa.x, fb.x), (fa.y < 0.0 || fb.y < 0.0) ? -mx : mx);
    return uvec4(floatBitsToUint(mm), combinePlanes(a.wz, b.wz).yx);
}

bool noSurfaceIn(uvec2 v) { return isinf(probeDistance(v.x)); }

// Bounds of texel t over its pyramid, as a cell (layer j - 1's max left 0): its own plane's,
// solid where the bake flagged the interval in front of it so; for an empty texel flagged beside a surface (layer 0 only), the least depth of the flagged
// neighbours' planes over the half of it toward each, which the silhouette pass stored in it
// (probeBesideDepth), or its hidden depth where that is less. One load a texel: a software
// rasterizer runs every branch of a shader for all its lanes, so the four neighbours' planes
// looked up here cost every texel of every layer (two fifths of the pass on llvmpipe).
// Its plane bound: its plane's offset along its normal (the walk's finest test places the
// plane at the texel's centre direction, fetchLayer: the same plane within float rounding),
// rounded down by 1e-5 of its distance; none for a plane through C or behind it seen edge-on,
// or an empty texel flagged beside a surface.
vec4 texelBounds(int slice, mat3 face, ivec2 t, out uvec2 plane) {
    uvec2 v = imageLoad(uProbeSurface, ivec3(t, slice)).xy;
    if (!noSurfaceIn(v)) {
        float offset;
        vec2 bounds = planeBounds(v, t, t, face, offset);
        offset -= 1e-5 * probeDistance(v.x);
        plane = offset > 0.0 ? uvec2((v.y & ~3u) | 1u, floatBitsToUint(offset)) : uvec2(PROBE_PLANE_NONE, 0u);
        return vec4(bounds, 0.0, (v.x & PROBE_TEXEL_SOLID_IN_FRONT) != 0u ? 1.0 : 0.0);
    }
    if ((v.y & PROBE_TEXEL_BESIDE_SURFACE) == 0u) {
        plane = kAnyPlane;
        return vec4(T_INF, T_INF, 0.0, 0.0);
    }
    plane = uvec2(PROBE_PLANE_NONE, 0u);
    return vec4(min(probeBesideDepth(v.x), probeHiddenDepth(v.y)), T_INF, 0.0, 0.0);  // and where the walk's hidden rule answers
}

void main() {
    uint z = gl_WorkGroupID.z;
    int p = int(faces[z]) / 6, f = int(faces[z]) % 6;
    int N = uProbeSize, top = uLevels - 1;
    ivec2 lid = ivec2(gl_LocalInvocationID.xy);
    ivec2 group = ivec2(gl_WorkGroupID.xy);
    mat3 face = mat3(faceM(f), faceS(f), faceT(f));

    // This invocation's block of texels: 8 x 8 from `base` (its level-3 cell), or the whole
    // face of a 2² or 4² probe in the first invocation.
    ivec2 cell3 = group * 8 + lid;
    bool small = top <= 2;
    bool holdsBlock = small ? lid == ivec2(0) : all(lessThan(cell3, ivec2(N >> 3)));
    ivec2 base = small ? ivec2(0) : 8 * cell3;
    int side1 = small ? N >> 1 : 4;  // level-1 cells a side in the block
    float prevMax[16];               // the previous layer's max per level-1 cell of the block
    for (int i = 0; i < 16; ++i) prevMax[i] = 0.0;
    if (gl_LocalInvocationIndex == 0u) sSurfaces = 0u;  // before the first barrier below

    for (int j = 0; j < uProbeLayers; ++j) {
        int slice = probeSlice(p, j, f);
        // Where layer j - 1 holds no surface anywhere in the workgroup's texels, neither does
        // layer j (each peels from behind the one before): every cell of the block is what its
        // empty texels give, (+inf, +inf) and no plane bound, stored without reading a texel
        // (sky, single walls: layers 1 and 2 are empty there). Decided for the whole workgroup
        // (sSurfaces, set before the barriers of layer j - 1's levels 4..6), and the stores in
        // a loop that runs once or not at all: llvmpipe runs the body of an `if` for every lane,
        // taken or not (as an `if`, this path made the pass 20-25 % slower at one layer, where it
        // never runs), and a loop only while a lane is in it. Decided per invocation (8 x 8
        // texels), the skip made the pass slower: the lanes of a SIMD batch ran both paths.
        bool emptyBefore = top >= 4 && j > 0 && (sSurfaces & (1u << uint(j - 1))) == 0u;
        for (int once = 0; once < (emptyBefore ? 1 : 0); ++once) {
            for (int i = 0; i < 16; ++i) prevMax[i] = T_INF;
            // One store a cell, levels 1 to 3 of the own block (16 + 4 + 1), then 4 to 6.
            const vec4 empty = vec4(T_INF, T_INF, T_INF, 0.0);  // what its empty texels give
            int count = holdsBlock ? 21 : 0;
            for (int c = 0; c < count; ++c) {
                int l = c < 16 ? 1 : c < 20 ? 2 : 3;
                int k = c < 16 ? c : c < 20 ? c - 16 : 0;
                int side = 8 >> l;
                put((base >> l) + ivec2(k % side, k / side), l, slice, empty, kAnyPlane);
            }
            for (int l = 4; l <= min(top, 6); ++l) {
                int side = 8 >> (l - 3);
                ivec2 c = group * side + lid;
                if (all(lessThan(lid, ivec2(side))) && all(lessThan(c, ivec2(N >> l)))) put(c, l, slice, empty, kAnyPlane);
            }
        }
        if (emptyBefore) continue;
        // Levels 1 to 3 in registers.
        vec4 b3 = kNone;
        uvec2 p3 = kAnyPlane;
        if (holdsBlock) {
            for (int q = 0; q < 4; ++q) {
                ivec2 c2 = ivec2(q & 1, q >> 1);  // level-2 cell in the block
                if (2 * c2.x >= side1 || 2 * c2.y >= side1) continue;
                vec4 b2 = kNone;
                uvec2 p2 = kAnyPlane;
                for (int c = 0; c < 4; ++c) {
                    ivec2 c1 = 2 * c2 + ivec2(c & 1, c >> 1);  // level-1 cell in the block
                    ivec2 t = base + 2 * c1;
                    uvec2 q0, q1, q2, q3;
                    vec4 b1 = combine(combine(texelBounds(slice, face, t, q0), texelBounds(slice, face, t + ivec2(1, 0), q1)),
                                      combine(texelBounds(slice, face, t + ivec2(0, 1), q2), texelBounds(slice, face, t + ivec2(1), q3)));
                    uvec2 p1 = combinePlanes(combinePlanes(q0, q1), combinePlanes(q2, q3));
                    int k = 4 * c1.y + c1.x;
                    b1.z = prevMax[k];
                    prevMax[k] = b1.y;
                    put((base >> 1) + c1, 1, slice, b1, p1);
                    b2 = combine(b2, b1);
                    p2 = combinePlanes(p2, p1);
                }
                if (top >= 2) put((base >> 2) + c2, 2, slice, b2, p2);
                b3 = combine(b3, b2);
                p3 = combinePlanes(p3, p2);
            }
            if (top >= 3) put(cell3, 3, slice, b3, p3);
        }
        if (top <= 3) continue;

        // Levels 4..6 in shared memory: level l has 8 >> (l - 3) cells a side in the group.
        barrier();  // the previous layer's last reads of sCells are done
        // p3 is PROBE_PLANE_ANY exactly where no texel of the block holds a surface or is
        // flagged beside one (such a texel only has the next layer computed in full).
        if (j + 1 < uProbeLayers && p3.x != PROBE_PLANE_ANY) atomicOr(sSurfaces, 1u << uint(j));
        sCells[lid.y][lid.x] = b3;
        sPlanes[lid.y][lid.x] = p3;
        int groupTop = min(top, 6);
        for (int l = 4; l <= groupTop; ++l) {
            barrier();
            int side = 8 >> (l - 3);
            bool inside = all(lessThan(lid, ivec2(side)));
            vec4 r = kNone;
            uvec2 rp = kAnyPlane;
            if (inside) {
                ivec2 q = 2 * lid;
                r = combine(combine(sCells[q.y][q.x], sCells[q.y][q.x + 1]), combine(sCells[q.y + 1][q.x], sCells[q.y + 1][q.x + 1]));
                rp = combinePlanes(combinePlanes(sPlanes[q.y][q.x], sPlanes[q.y][q.x + 1]),
                                   combinePlanes(sPlanes[q.y + 1][q.x], sPlanes[q.y + 1][q.x + 1]));
            }
            barrier();
            if (inside) {
                sCells[lid.y][lid.x] = r;
                sPlanes[lid.y][lid.x] = rp;
                ivec2 c = group * side + lid;
                if (all(lessThan(c, ivec2(N >> l)))) put(c, l, slice, r, rp);
            }
        }
    }
    if (top <= 6) return;

    // Levels 7.. need every workgroup's level-6 cells: the last workgroup of the face builds
    // them, every layer. Its own writes and the others' are visible once the counter says all
    // are done.
    memoryBarrierImage();
    barrier();
    if (gl_LocalInvocationIndex == 0u) sLast = atomicAdd(done[z], 1u) == gl_NumWorkGroups.x * gl_NumWorkGroups.y - 1u;
    barrier();
    if (!sLast) return;
    memoryBarrierImage();
    for (int l = 7; l <= top; ++l) {
        int side = N >> l;
        for (int i = int(gl_LocalInvocationIndex); i < side * side * uProbeLayers; i += 64) {
            int slice = probeSlice(p, i / (side * side), f);
            int k = i % (side * side);
            ivec2 c = ivec2(k % side, k / side), q = 2 * c;
            uvec4 r = combineStored(combineStored(imageLoad(uHierarchy, ivec3(hierarchyCell(q, l - 1), slice)),
                                                  imageLoad(uHierarchy, ivec3(hierarchyCell(q + ivec2(1, 0), l - 1), slice))),
                                    combineStored(imageLoad(uHierarchy, ivec3(hierarchyCell(q + ivec2(0, 1), l - 1), slice)),
                                                  imageLoad(uHierarchy, ivec3(hierarchyCell(q + ivec2(1, 1), l - 1), slice))));
            imageStore(uHierarchy, ivec3(hierarchyCell(c, l), slice), r);
        }
        memoryBarrierImage();
        barrier();
    }
}
