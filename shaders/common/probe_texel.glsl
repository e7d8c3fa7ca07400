// One probe texel's surface on one depth layer, as the bake writes it and the trace reads it:
// an RG32UI texel, so the finest test takes one fetch per layer (src/passes/probes.h).
//   x = the true distance |P - C| as float bits (bits 0-30; +inf: no surface on this layer, sky
//       or fewer surfaces than layers along the texel's direction), bit 31 (the float's sign,
//       a distance has none) = the interval in front of this layer is solid: this texel is a
//       back face right behind a front face on the layer before (set by the bake, read by the
//       hierarchy without fetching that layer);
//   y = the unit normal facing C, octahedral, 15 bits per coordinate (bits 17-31 and 2-16:
//       about 1e-4 rad, far below a texel's angular size at any probe size cubetrace takes),
//       bit 1 = mirror material, bit 0 = back-facing (the mesh's own normal points away from C).
// The facing bit is what tells a closed solid (a front face, then its back face: solid in
// between) from an open surface (a panel: free space behind it).
// A texel with no surface on its layer has no normal: there y is 0 but, on layer 0, for what
// the silhouette pass (probe_silhouettes.comp.glsl) finds where a neighbour in the same face
// holds a surface whose true edge may reach into this texel (x then keeps the exponent bits
// of +inf, so it still reads as no surface, and bits 0-22 hold the least depth the flagged
// neighbours' planes reach over the half of the texel toward each, the bound the min/max
// hierarchy takes for the texel: the top 23 bits of its float, rounded down; probeBesideCode):
//   bits 2-5  one per such neighbour (+S, -S, +T, -T: bit 2 + k, besideStep(k)); the walk then
//             looks at those neighbours' planes (common/probe_trace.glsl, besideSurface);
//   bits 6-15  the least distance from C at which one of the sub-sample rays (those of bits
//             16-31 the walk reads) met a surface on no flagged neighbour's plane: one the rasterizer missed at the
//             texel's centre (the far part of a surface seen nearly edge-on, a part thinner
//             than a texel), as a 10-bit float rounded down (probeHiddenCode; 0: none). A ray
//             through the texel that gets that far is unknown (the walk's hidden rule);
//   bits 16-31 4 x 4 sub-samples of the texel, bit 16 + a + 4 b for the direction through
//             ((a + 0.5) / 4, (b + 0.5) / 4) of the texel: set where an exact ray from C meets a
//             surface on a flagged neighbour's plane there (that surface goes on into this
//             texel). Only the half toward each flagged neighbour is sampled (coverAt reads no
//             other).

#define PROBE_TEXEL_BACK 1u
#define PROBE_TEXEL_MIRROR 2u
#define PROBE_TEXEL_BESIDE_SHIFT 2u
#define PROBE_TEXEL_BESIDE_SURFACE 0x3Cu  // any of the four
#define PROBE_TEXEL_HIDDEN_SHIFT 6u
#define PROBE_TEXEL_COVER_SHIFT 16u
#define PROBE_TEXEL_SOLID_IN_FRONT 0x80000000u

// The neighbour of bit PROBE_TEXEL_BESIDE_SHIFT + k.
ivec2 besideStep(int k) { return k == 0 ? ivec2(1, 0) : k == 1 ? ivec2(-1, 0) : k == 2 ? ivec2(0, 1) : ivec2(0, -1); }

// Sub-sample (row, col) of an empty texel as seen from its edge toward neighbour q =
// besideStep(k): row 0 and 1 the two nearest that edge (row 2 would be past the centre), col
// along it in increasing S or T. Its bit in y.
uint coverBit(ivec2 q, int row, int col) {
    int a = q.x > 0 ? 3 - row : q.x < 0 ? row : col;
    int b = q.y > 0 ? 3 - row : q.y < 0 ? row : col;
    return 1u << (PROBE_TEXEL_COVER_SHIFT + uint(a + 4 * b));
}

// +inf where the exponent bits are all ones: no surface (whatever bits 0-22 hold).
float probeDistance(uint x) { return uintBitsToFloat(min(x & 0x7FFFFFFFu, 0x7F800000u)); }

// A distance h > 0 in bits 6-15 of y, rounded down: a 5-bit exponent (2^-15 .. 2^15, code 1 ..
// 31) and a 5-bit mantissa, so the decoded distance lies within 1/32 below h (above 2^16:
// about 2^16). None (h at or past PROBE_TEXEL_NONE, the walk's T_INF): 0.
#define PROBE_TEXEL_NONE 3.0e38
uint probeHiddenCode(float h) {
    if (!(h < PROBE_TEXEL_NONE)) return 0u;
    int e;
    float m = frexp(max(h, exp2(-15.0)), e);  // h = m 2^e, m in [0.5, 1)
    --e;                                        // h = (2 m) 2^e, 2 m in [1, 2)
    uint mantissa = e > 15 ? 31u : uint(min(floor((2.0 * m - 1.0) * 32.0), 31.0));
    return ((uint(clamp(e, -15, 15) + 16) << 5) | mantissa) << PROBE_TEXEL_HIDDEN_SHIFT;
}

// x of an empty texel flagged beside a surface: the depth d >= 0 rounded down to the top 23
// bits of its float (code 1 for 0; 0: none, d at or past PROBE_TEXEL_NONE).
uint probeBesideCode(float d) {
    if (!(d < PROBE_TEXEL_NONE)) return 0x7F800000u;
    return 0x7F800000u | max(floatBitsToUint(max(d, 0.0)) >> 8u, 1u);
}

// The depth x holds (probeBesideCode); PROBE_TEXEL_NONE when none.
float probeBesideDepth(uint x) {
    uint c = x & 0x7FFFFFu;
    return c == 0u ? PROBE_TEXEL_NONE : c == 1u ? 0.0 : uintBitsToFloat(c << 8u);
}

// The distance bits 6-15 of y hold (probeHiddenCode); PROBE_TEXEL_NONE when none.
float probeHiddenDepth(uint y) {
    uint c = (y >> PROBE_TEXEL_HIDDEN_SHIFT) & 0x3FFu;
    if (c == 0u) return PROBE_TEXEL_NONE;
    return exp2(float(int(c >> 5u) - 16)) * (1.0 + float(c & 31u) / 32.0);
}

vec2 octSign(vec2 v) { return vec2(v.x >= 0.0 ? 1.0 : -1.0, v.y >= 0.0 ? 1.0 : -1.0); }

vec2 octEncode(vec3 n) {
    n /= abs(n.x) + abs(n.y) + abs(n.z);
    return n.z >= 0.0 ? n.xy : (1.0 - abs(n.yx)) * octSign(n.xy);
}

// The direction of e, not unit length (between 1/sqrt(3) and 1): for uses that only need it
// up to scale.
vec3 octDecodeUnnormalized(vec2 e) {
    vec3 n = vec3(e, 1.0 - abs(e.x) - abs(e.y));
    if (n.z < 0.0) n.xy = (1.0 - abs(n.yx)) * octSign(n.xy);
    return n;
}

vec3 octDecode(vec2 e) { return normalize(octDecodeUnnormalized(e)); }

// 32766 steps of each octahedral coordinate, an even number so that 0 is a step: an
// axis-aligned normal's zero components, whatever their float noise or sign, get one code
// (with 32767, 0 fell halfway between two codes, and one flat wall's texels got either; the
// hierarchy's plane bounds need one).
#define PROBE_NORMAL_STEPS 32766.0
uint packProbeNormal(vec3 n, bool backFacing, bool mirror) {
    uvec2 q = uvec2(round(clamp(octEncode(n) * 0.5 + 0.5, 0.0, 1.0) * PROBE_NORMAL_STEPS));
    return (q.x << 17) | (q.y << 2) | (mirror ? PROBE_TEXEL_MIRROR : 0u) | (backFacing ? PROBE_TEXEL_BACK : 0u);
}

// The octahedral coordinates of a packed normal, in [-1, 1]^2.
vec2 probeNormalOct(uint y) { return vec2(float((y >> 17) & 0x7FFFu), float((y >> 2) & 0x7FFFu)) / PROBE_NORMAL_STEPS * 2.0 - 1.0; }

vec3 unpackProbeNormal(uint y) { return octDecode(probeNormalOct(y)); }
