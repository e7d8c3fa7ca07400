// Tracing one ray through one probe's layered depth profile (DESIGN.md, "Tracing a ray through
// one probe", "Coverage"). The ray P(t) = O + t D is taken into probe space (o = O - C).
//
// Cube faces follow OpenGL's table (common/cube.glsl, src/passes/cube_math.h): on face f with
// major axis M_f, the face coordinates of a point p are sc = (p . S_f) / (p . M_f) and
// tc = (p . T_f) / (p . M_f), texel (i, j) = floor((sc, tc) * 0.5 + 0.5) * N. Along the ray
// each coordinate is (a + b t) / (c + e t): monotone in t, and the t where it crosses a texel
// boundary b is closed-form: t = (b (o.M) - o.S) / (D.S - b (D.M)).
//
// Layers: a texel stores the first K surfaces along its direction (common/probe_texel.glsl),
// each reconstructed as the plane through its stored point with its stored normal; with
// g(t) = (o + t D - S) . n the ray is in front of a layer (on C's side) where g > 0. They
// split the texel's direction into intervals: interval j lies behind layers 0..j-1 and in
// front of layer j. The walk carries the interval the ray is in (j) and, per texel, the two
// layers that bound it (lo = j - 1, hi = j). Rules, shared by every variant:
//  - inside a texel the ray hits when it crosses hi going away from C or lo coming back;
//  - at a texel boundary, the interval may change. When the layer the ray now lies on the
//    other side of continues (within PROBE_CONTINUITY, relative, along the boundary
//    direction) the layer the ray was next to in the previous texel, the ray crossed that
//    surface on the boundary: a hit (watertight). Otherwise the surfaces end there (a
//    silhouette) and the ray simply goes on in its new interval;
//  - an interval is usable when the layers decide it: not behind all K layers (more surfaces
//    may lie beyond), and not solid (a front face then a back face: inside a closed object,
//    which a ray reaches only through a surface the probe sees edge-on). Entering an unusable
//    interval, or starting in one, is unknown: another probe or the fallback must answer;
//  - a hit on a silhouette texel (a neighbour does not continue its surface) is not trusted:
//    unknown; nor is a ray that, in a texel with no surface at all, goes through the plane of
//    a neighbour's layer 0 there (besideSurface: that surface's edge may reach into it). On
//    layer 0 against the sky the silhouette pass's sub-samples of the empty texel settle both
//    to a quarter texel (coverAt); nor is a ray through such a texel that gets as far from C as
//    a surface one of its sub-samples met off every neighbour's plane (the hidden rule);
//  - nor is a hit the texels cannot place within PROBE_HIT_PRECISION of the ray's length: the
//    gap between its plane and a neighbour's along their boundary bounds how far the true
//    surface may be, and a short segment to a curved surface can be shorter than that allows;
//  - the walk ends when the ray's direction from C stops changing (t -> inf): sky when the ray
//    is behind every surface of a texel with fewer than K, unknown otherwise.
// With one layer this is the plain distance cube map: any interval past layer 0 is unknown.
// docs/tracing.md explains the rules and their one constant.

#ifndef PROBE_CONTINUITY
#define PROBE_CONTINUITY 0.02
#endif
// How far off a hit may be, relative to the ray's length, for the probe to answer it: the 1 %
// that hit accuracy is measured to (docs/accuracy.md). onSilhouette estimates it.
#ifndef PROBE_HIT_PRECISION
#define PROBE_HIT_PRECISION 0.01
#endif

#define PROBE_UNKNOWN 0
#define PROBE_HIT 1
#define PROBE_SKY 2
#define PROBE_BEYOND 3  // reached tLimit (a nearer exact hit, e.g. the reflector itself) first
// Inside the walks only: a hit still to be checked against the silhouette rule (onSilhouette),
// which the walk does once after its loop. Either way the walk ends there; on a SIMD machine
// the check then runs once for all rays together instead of once per step in which some ray
// of the batch hits (a quarter of sphere-room's reflection pass on llvmpipe).
#define PROBE_HIT_TO_CHECK 4

// Why a walk ended unknown: the walk sets probeWhy where it gives up, the path records the
// nearest probe's (common/rays.glsl, info bits 21-24). The same codes as UnknownReason
// (include/cubetrace/renderer.h), named by unknownReasonName (src/renderer.cpp).
#define PROBE_WHY_NONE 0u
#define PROBE_WHY_BEHIND_LAYERS 1u  // behind all K layers: more surfaces along the texel than layers
#define PROBE_WHY_SOLID 2u          // in an interval the layers show solid (inside a closed solid as seen from C)
#define PROBE_WHY_SILHOUETTE 3u     // a hit within a texel of an edge no neighbour continues
#define PROBE_WHY_PRECISION 4u      // the texel planes place the hit no better than 1 % of the segment
#define PROBE_WHY_BESIDE 5u         // beside an edge against the sky: the sub-samples do not decide
#define PROBE_WHY_HIDDEN 6u         // a surface no texel centre holds may lie here (the hidden rule)
#define PROBE_WHY_RECEDING 7u       // past the last sample of a surface that may recede into the texel
#define PROBE_WHY_FROM_BEHIND 8u    // met its surface from behind, and no second probe gave the same answer
#define PROBE_WHY_STEPS 9u          // the walk's step limit
uint probeWhy = PROBE_WHY_NONE;

#define T_INF 3.0e38

#include "common/probe_texel.glsl"

layout(binding = 3) uniform samplerCubeArray uProbeRadiance;       // linear filter, seamless: cube k P + p
// The texels the walk reads one by one are loaded as images: the same bytes as a texelFetch,
// without the sampler path a software rasterizer runs for every fetch (a third less time
// building the hierarchy on llvmpipe).
layout(binding = 4, rg32ui) uniform readonly uimage2DArray uProbeSurface;  // slice 6 (k P + p) + f
layout(binding = 5) uniform sampler2DArray uProbeRadianceLayers;   // the radiance, nearest texels

struct ProbeInfo {
    vec4 center;  // xyz world centre, w = far distance (beyond every surface the probe stored)
};
layout(std430, binding = 5) readonly buffer Probes {
    ProbeInfo probes[];
};
uniform int uProbeSize;    // face resolution N
uniform int uProbeCount;   // P
uniform int uProbeLayers;  // K
// World box around every surface the probes hold (ProbeSet::contents, padded); min > max: none.
uniform vec3 uProbeContentMin = vec3(0.0);
uniform vec3 uProbeContentMax = vec3(-1.0);

int probeSlice(int probe, int layer, int f) { return 6 * (layer * uProbeCount + probe) + f; }

// Where cell c of level l >= 1 of the min/max hierarchy lies in its slice's atlas (one RG32F
// texel per cell): level 1 (N/2 a side) at the origin, then levels 2, 3, ... stacked in a
// column to its right, so a slice is (N/2 + N/4) x N/2 texels and the coarse levels a walk
// reads again and again sit together (shaders/probe_hierarchy.comp.glsl builds it).
ivec2 hierarchyCell(ivec2 c, int l) {
    int halfSize = uProbeSize >> 1;
    return l == 1 ? c : c + ivec2(halfSize, halfSize - (uProbeSize >> (l - 1)));
}

// A cell's plane bound (the hierarchy's z and w): where every surface of a layer in the cell
// lies on planes of one normal n (a flat wall, floor or panel: the same packed normal in every
// texel), the least h = dot(S, -n) of their texel points S. A point x with dot(x, -n) < h is in
// front of all of them (on C's side), whatever its direction from C: a ray that grazes a flat
// surface stays in front of it, which the distance bounds, a sphere about C, cannot tell at
// any level coarser than a texel. w = the texels' packed normal with bit 0 set (the facing and
// mirror bits dropped), PROBE_PLANE_ANY where the cell holds no surface on the layer at all,
// PROBE_PLANE_NONE where the normals differ or an empty texel beside a surface (the walk's
// besideSurface and hidden rules) is in the cell.
#define PROBE_PLANE_NONE 0u
#define PROBE_PLANE_ANY 2u

// The normal a plane key holds, pointing away from C (-n), unit length as the finest test's.
vec3 planeKeyDirection(uint key) { return -unpackProbeNormal(key); }

// The union of two cells' plane bounds (key, h as float bits).
uvec2 combinePlanes(uvec2 a, uvec2 b) {
    if (a.x == PROBE_PLANE_ANY) return b;
    if (b.x == PROBE_PLANE_ANY || a == b) return a;
    if (a.x != b.x) return uvec2(PROBE_PLANE_NONE, 0u);
    return uvec2(a.x, floatBitsToUint(min(uintBitsToFloat(a.y), uintBitsToFloat(b.y))));
}

// The hierarchy fetches of this invocation's walks (one of kProbeHierarchyTexelBytes each, of
// its fetches; the other walks make none).
uint probeHierarchyFetches = 0u;

struct ProbeResult {
    int status;
    float t;       // ray parameter of the hit (world units along the unit direction)
    vec3 normal;   // stored unit normal at the hit (probe space = world orientation), facing C
    bool mirror;   // the hit surface is a mirror (--self probe)
    bool back;     // the hit surface's mesh normal points away from C
    int layer;     // the layer hit
    int face;
    ivec2 texel;   // the texel whose surface was hit
    bool nearest;  // a layer-0 hit that the sub-samples of an empty texel beside it decided:
                   // its texel's radiance alone, not filtered with the empty texel's (probeRadiance)
    bool candidate;  // PROBE_UNKNOWN with a hit this probe alone cannot confirm (t, normal, layer,
                     // face, texel are that hit's): a second probe's that agrees confirms it (tracePath)
};

// Face f's basis, by selects instead of a dynamically indexed constant array (which a SIMD
// software rasterizer gathers lane by lane on every use): M = +-the axis f / 2; S and T as
// OpenGL's table.
vec3 faceM(int f) {
    float s = (f & 1) != 0 ? -1.0 : 1.0;
    int a = f >> 1;
    return vec3(a == 0 ? s : 0.0, a == 1 ? s : 0.0, a == 2 ? s : 0.0);
}
vec3 faceS(int f) { return f < 2 ? vec3(0.0, 0.0, f == 0 ? -1.0 : 1.0) : vec3(f == 5 ? -1.0 : 1.0, 0.0, 0.0); }
vec3 faceT(int f) { return f == 2 ? vec3(0.0, 0.0, 1.0) : f == 3 ? vec3(0.0, 0.0, -1.0) : vec3(0.0, -1.0, 0.0); }

int faceOfAxis(vec3 m) {  // m = +-unit axis
    if (m.x != 0.0) return m.x > 0.0 ? 0 : 1;
    if (m.y != 0.0) return m.y > 0.0 ? 2 : 3;
    return m.z > 0.0 ? 4 : 5;
}

int faceOf(vec3 p) {
    vec3 a = abs(p);
    if (a.x >= a.y && a.x >= a.z) return p.x >= 0.0 ? 0 : 1;
    if (a.y >= a.z) return p.y >= 0.0 ? 2 : 3;
    return p.z >= 0.0 ? 4 : 5;
}

vec2 faceCoords(int f, vec3 p) { return vec2(dot(p, faceS(f)), dot(p, faceT(f))) / dot(p, faceM(f)); }

ivec2 texelOf(vec2 sc) { return clamp(ivec2(floor((sc * 0.5 + 0.5) * float(uProbeSize))), ivec2(0), ivec2(uProbeSize - 1)); }

// Unnormalized direction through the centre of texel (i, j) of face f.
vec3 texelDirection(int f, ivec2 ij) {
    vec2 sc = (vec2(ij) + 0.5) / float(uProbeSize) * 2.0 - 1.0;
    return faceM(f) + sc.x * faceS(f) + sc.y * faceT(f);
}

// Bounds of the plane of texel p (its surface texel v) over the pyramid of texel c: c = p for
// a texel's own surface, a neighbour for the plane that may reach into an empty texel (the
// min/max hierarchy, probe_hierarchy.comp.glsl, and the silhouette pass, which stores the
// latter in the empty texel). Along
// W(u, v) = M + u S + v T (unnormalized, |W| = sqrt(1 + u^2 + v^2)) the plane through P with
// normal n = -m lies at depth h |W| / (W . m), h = P . m. W . m is linear in (u, v), so its
// extremes over the texel's rectangle are at corners, and |W| has closed-form extremes:
// min |W| / max (W . m) and max |W| / min (W . m) bound the depth from both sides without a
// normalize (+inf where a direction of the texel sees the plane edge-on).
// The depth does not change with the length of m: the decoded normal is used unnormalized.
// `face` = (M, S, T) of the texel's face (the hierarchy looks it up once per invocation).
// For a neighbour's plane (p = c + q) only the half of texel c toward it counts: where the
// walk's besideSurface rule looks.
// `offset`: the plane's offset along its unit normal away from C, dot(S, -n) (what the
// hierarchy's plane bound takes), from the same terms.
vec2 planeBounds(uvec2 v, ivec2 p, ivec2 c, mat3 face, out float offset) {
    float d = probeDistance(v.x);
    vec3 m = -octDecodeUnnormalized(probeNormalOct(v.y));
    float texel = 2.0 / float(uProbeSize);
    vec2 pc = (vec2(p) + 0.5) * texel - 1.0;
    vec2 lo = vec2(c) * texel - 1.0, hi = lo + texel;
    ivec2 q = p - c;
    vec2 mid = lo + 0.5 * texel;
    lo = mix(lo, mid, greaterThan(q, ivec2(0)));
    hi = mix(hi, mid, lessThan(q, ivec2(0)));
    vec3 abt = m * face;  // (M . m, S . m, T . m)
    float a = abt.x, bs = abt.y, bt = abt.z;
    float h = d * (a + bs * pc.x + bt * pc.y) * inversesqrt(1.0 + dot(pc, pc));
    offset = h * inversesqrt(dot(m, m));
    float dotMax = a + max(bs * lo.x, bs * hi.x) + max(bt * lo.y, bt * hi.y);
    float dotMin = a + min(bs * lo.x, bs * hi.x) + min(bt * lo.y, bt * hi.y);
    vec2 far2 = max(lo * lo, hi * hi);
    vec2 near2 = mix(min(lo * lo, hi * hi), vec2(0.0), lessThanEqual(lo * hi, vec2(0.0)));
    float mn = 0.0, mx = T_INF;  // a plane quantized edge-on through C: never skipped
    if (h > 0.0 && dotMax > 0.0) {
        mn = h * sqrt(1.0 + near2.x + near2.y) / dotMax;
        if (p == c) mn = min(mn, d);
        if (dotMin > 0.0) mx = h * sqrt(1.0 + far2.x + far2.y) / dotMin;
    } else if (h > 0.0 && p != c) {
        mn = T_INF;  // no direction of texel c meets the neighbour's plane in front of C
    }
    // Round outward by a few ulps: the walk compares against these in float.
    mn *= 1.0 - 1e-5;
    mx = mx >= T_INF ? T_INF : mx * (1.0 + 1e-5);
    return vec2(mn, mx);
}

vec2 planeBounds(uvec2 v, ivec2 p, ivec2 c, mat3 face) {
    float offset;
    return planeBounds(v, p, c, face, offset);
}

// One layer of one texel: the plane through S with normal n (probe space, facing C).
struct TexelPlane {
    bool sky;  // no surface on this layer
    vec3 point;
    vec3 normal;
    bool back;    // back-facing: the mesh's own normal points away from C
    bool mirror;
    uint beside;  // sky on layer 0, but neighbours in the face hold a surface there: bit k for besideStep(k)
    uint cover;   // then the texel's y, with its sub-samples (coverAt)
};

TexelPlane noSurface() {
    TexelPlane s;
    s.sky = true;
    s.point = vec3(0.0);
    s.normal = vec3(0.0);
    s.back = false;
    s.mirror = false;
    s.beside = 0u;
    s.cover = 0u;
    return s;
}

TexelPlane fetchLayer(int probe, int layer, int f, ivec2 ij, inout uint fetches) {
    uvec2 v = imageLoad(uProbeSurface, ivec3(ij, probeSlice(probe, layer, f))).xy;
    ++fetches;
    TexelPlane s = noSurface();
    float d = probeDistance(v.x);
    if (isinf(d)) {
        s.beside = (v.y & PROBE_TEXEL_BESIDE_SURFACE) >> PROBE_TEXEL_BESIDE_SHIFT;
        s.cover = v.y;
        return s;
    }
    s.sky = false;
    s.point = normalize(texelDirection(f, ij)) * d;
    s.normal = unpackProbeNormal(v.y);
    s.back = (v.y & PROBE_TEXEL_BACK) != 0u;
    s.mirror = (v.y & PROBE_TEXEL_MIRROR) != 0u;
    return s;
}

// g(t) = (o + t D - S) . n: > 0 in front of the plane (on the probe's side).
float planeG(TexelPlane s, vec3 o, vec3 d, float t) { return dot(o + t * d - s.point, s.normal); }

// Distance from C along unit direction w to the plane (+inf when w runs parallel or away).
float planeDepth(TexelPlane s, vec3 w) {
    float den = dot(w, s.normal);
    float num = dot(s.point, s.normal);
    return (den < 0.0 && num < 0.0) ? num / den : T_INF;
}

// Whether two texels' planes describe one continuous surface where the ray crosses from one
// to the other (direction w from C).
bool continuousAcross(TexelPlane a, TexelPlane b, vec3 w) {
    if (a.sky || b.sky) return false;
    float la = planeDepth(a, w), lb = planeDepth(b, w);
    return la < T_INF && lb < T_INF && abs(la - lb) <= PROBE_CONTINUITY * min(la, lb);
}

// Whether the interval between lo (layer j - 1) and hi (layer j) can be walked: inside a
// closed solid it cannot (lo a front face, hi a back face), nor behind all K layers. Where it
// cannot, probeWhy says which.
bool usable(int j, TexelPlane lo, TexelPlane hi) {
    if (j >= uProbeLayers) {
        probeWhy = PROBE_WHY_BEHIND_LAYERS;
        return false;
    }
    if (j == 0 || lo.back || hi.sky || !hi.back) return true;
    probeWhy = PROBE_WHY_SOLID;
    return false;
}

// What the sub-samples of an empty layer-0 texel (its y: `cover`, probe_silhouettes.comp.glsl)
// say of the surface of its neighbour q = besideStep(k) at the point `pos` (texel units from
// the texel's corner, the face's S and T): whether it goes on there. The sub-samples around the
// point decide: rows 0 and 1 from the edge toward q at 1/8 and 3/8 of a texel, with the
// neighbour's side of the edge (row -1, where its surface is) and the texel's centre (row 2,
// where it is not) past them. All covered: the surface is there; none: it is not; between a
// covered and a free one: not known.
#define COVER_FREE 0
#define COVER_HIT 1
#define COVER_UNKNOWN 2
int coverAt(uint cover, ivec2 q, vec2 pos) {
    bool alongS = q.x != 0;
    float fromEdge = alongS ? (q.x > 0 ? 1.0 - pos.x : pos.x) : (q.y > 0 ? 1.0 - pos.y : pos.y);
    float row = clamp(fromEdge * 4.0 - 0.5, -1.0, 1.5);
    float col = clamp((alongS ? pos.y : pos.x) * 4.0 - 0.5, 0.0, 3.0);
    int r0 = int(floor(row)), c0 = int(floor(col));
    bool any = false, all = true;
    for (int i = 0; i < 4; ++i) {
        int r = r0 + (i & 1), c = min(c0 + (i >> 1), 3);
        bool covered = r < 0 || (r < 2 && (cover & coverBit(q, r, c)) != 0u);
        any = any || covered;
        all = all && covered;
    }
    return all ? COVER_HIT : any ? COVER_UNKNOWN : COVER_FREE;
}

// Whether a hit at probe-space point p on texel (f, ij)'s layer `layer` lies where the layer's
// surface may end: the rasterizer found the surface at the texel's centre; toward a neighbour
// that holds no layer continuing it the surface's true edge runs somewhere between the two
// centres, so the plane may extend past the object there. The hit is trusted when it lies on
// the centre's side away from every such neighbour (between surface samples on both sides),
// so only the neighbours toward which p is offset from the centre are looked at (two of four,
// across face edges too). A neighbour's continuation is looked for on the same layer first,
// then one up and one down (a surface keeps its layer index but where a nearer one starts or
// ends). On layer 0, a neighbour in the face that sees sky may say with its sub-samples
// (coverAt) that the surface goes on past the edge where p is: trusted, and `nearest` says the
// hit's radiance is its texel's alone (a filter would blend in the empty texel's).
bool onSilhouette(int probe, int layer, int f, ivec2 ij, TexelPlane s, vec3 p, vec3 d, float segment, out bool nearest,
                  inout uint fetches) {
    nearest = false;
    vec2 offset = (faceCoords(f, p) * 0.5 + 0.5) * float(uProbeSize) - (vec2(ij) + 0.5);
    vec3 w0 = normalize(texelDirection(f, ij));
    for (int k = 0; k < 2; ++k) {
        ivec2 step = k == 0 ? ivec2(offset.x >= 0.0 ? 1 : -1, 0) : ivec2(0, offset.y >= 0.0 ? 1 : -1);
        // texelDirection beyond the face's edge points into the adjacent face.
        vec3 w = texelDirection(f, ij + step);
        int fn = faceOf(w);
        ivec2 nij = texelOf(faceCoords(fn, w));
        vec3 wb = normalize(w0 + normalize(w));
        bool found = false, deeper = true;
        TexelPlane same = noSurface();  // the neighbour's layer `layer`
        for (int m = 0; m < 3 && !found; ++m) {
            int l = layer + (m == 0 ? 0 : m == 1 ? -1 : 1);
            if (l < 0 || l >= uProbeLayers || (m == 2 && !deeper)) continue;
            TexelPlane nb = fetchLayer(probe, l, fn, nij, fetches);
            if (m == 0) same = nb;
            found = continuousAcross(s, nb, wb);
            deeper = deeper && !nb.sky;  // nothing on this layer: nothing deeper either
            if (found) {
                // The two planes' gap along their shared boundary bounds how far the true
                // surface may lie from this plane; along the ray that is gap (w . n) / (d . n).
                float gap = abs(planeDepth(s, wb) - planeDepth(nb, wb)) * abs(dot(wb, s.normal)) / max(abs(dot(d, s.normal)), 1e-3);
                if (gap > PROBE_HIT_PRECISION * segment) {
                    probeWhy = PROBE_WHY_PRECISION;
                    return true;
                }
            }
        }
        if (!found && layer == 0 && fn == f && same.sky) {
            found = coverAt(same.cover, -step, (faceCoords(f, p) * 0.5 + 0.5) * float(uProbeSize) - vec2(nij)) == COVER_HIT;
            nearest = nearest || found;
        }
        if (!found) {
            probeWhy = PROBE_WHY_SILHOUETTE;
            return true;
        }
    }
    return false;
}

ProbeResult probeResult(int status, float t, TexelPlane s, int layer, int f, ivec2 ij) {
    ProbeResult r;
    r.status = status;
    r.t = t;
    r.normal = s.normal;
    r.mirror = s.mirror;
    r.back = s.back;
    r.layer = layer;
    r.face = f;
    r.texel = ij;
    r.nearest = false;
    r.candidate = false;
    return r;
}

// Where the ray o + t d (world space, any origin) leaves the box of the probes' contents for
// good: past it the probes hold nothing to cross, so a walk there ends as leaving the scene.
// Negative when it is outside and moving away already; T_INF without a box.
float contentExit(vec3 origin, vec3 d) {
    if (any(greaterThan(uProbeContentMin, uProbeContentMax))) return T_INF;
    vec3 bound = mix(uProbeContentMin, uProbeContentMax, greaterThan(d, vec3(0.0)));
    vec3 t = (bound - origin) / d;  // an axis the ray is parallel to never bounds it
    return min(min(d.x != 0.0 ? t.x : T_INF, d.y != 0.0 ? t.y : T_INF), d.z != 0.0 ? t.z : T_INF);
}

// The ray leaves the scene in front of everything the probe stored: sky, unless an exact hit
// (tLimit, e.g. the reflector itself) lies ahead on it.
ProbeResult leaves(float tLimit, int f, ivec2 ij) {
    return probeResult(tLimit < T_INF ? PROBE_BEYOND : PROBE_SKY, tLimit < T_INF ? tLimit : T_INF, noSurface(), -1, f, ij);
}

// g of a layer at the ray's origin texel. --self probe: the ray leaves a mirror the probe
// stored; when a mirror layer's plane passes through the origin (to the continuity
// tolerance) that is the surface the ray leaves, and its side is the side the ray moves to
// (instead of a bias). `own` tells the walk not to test that plane for a crossing here.
float originG(TexelPlane s, vec3 o, vec3 d, float t, bool first, inout bool own) {
    float g = planeG(s, o, d, t);
#ifdef SELF_PROBE
    if (first && s.mirror && abs(g) <= PROBE_CONTINUITY * length(o)) {
        own = true;
        return dot(d, s.normal) >= 0.0 ? 1.0 : -1.0;
    }
#endif
    return g;
}

// Where in texel (f, ij) the point at t lies: the interval j (returned) and its bounding
// layers lo, hi, searched from the interval `hint` the ray was in (usually the answer: one
// fetch, two when j > 0). `crossed` is the first layer found on the other side of what the
// hint says (layer hint when the ray is now behind it, layer hint - 1 when in front of it),
// sky when the interval did not change or changed only because layers ran out.
int locate(int probe, int f, ivec2 ij, vec3 o, vec3 d, float t, int hint, bool first, out TexelPlane lo, out TexelPlane hi,
           out TexelPlane crossed, out int crossedLayer, out bool ownLo, out bool ownHi, inout uint fetches) {
    int K = uProbeLayers;
    int j = min(hint, K);
    lo = noSurface();
    hi = noSurface();
    crossed = noSurface();
    crossedLayer = -1;
    ownLo = false;
    ownHi = false;
    bool own = false;
    if (j < K) hi = fetchLayer(probe, j, f, ij, fetches);
    if (j < K && !hi.sky && originG(hi, o, d, t, first, own) < 0.0) {
        // Behind layer `hint`: walk up until in front of a layer (or past the last).
        crossed = hi;
        crossedLayer = j;
        do {
            lo = hi;
            ownLo = own;
            own = false;
            ++j;
            hi = j < K ? fetchLayer(probe, j, f, ij, fetches) : noSurface();
        } while (j < K && !hi.sky && originG(hi, o, d, t, first, own) < 0.0);
        ownHi = own;
        return j;
    }
    ownHi = own;
    if (j == 0) return 0;
    own = false;
    lo = fetchLayer(probe, j - 1, f, ij, fetches);
    if (!lo.sky && originG(lo, o, d, t, first, own) < 0.0) {
        ownLo = own;
        return j;
    }
    // In front of layer hint - 1 too: walk down until behind a layer (or at interval 0).
    if (!lo.sky) {
        crossed = lo;
        crossedLayer = j - 1;
    }
    for (;;) {
        hi = lo;
        ownHi = own;
        own = false;
        --j;
        if (j == 0) {
            lo = noSurface();
            return 0;
        }
        lo = fetchLayer(probe, j - 1, f, ij, fetches);
        if (!lo.sky && originG(lo, o, d, t, first, own) < 0.0) {
            ownLo = own;
            return j;
        }
        if (crossedLayer < 0 && !lo.sky) {
            crossed = lo;
            crossedLayer = j - 1;
        }
    }
    return j;
}

// The finest test over one texel for t in [t0, t1] (t1 may be T_INF), the ray in interval j
// between lo and hi: the first plane crossing, or -1. Sets tHit and which layer (j or j - 1).
float crossingIn(int j, TexelPlane lo, TexelPlane hi, bool ownLo, bool ownHi, vec3 o, vec3 d, float t0, float t1, out int layer) {
    layer = -1;
    float tHit = T_INF;
    if (!hi.sky && !ownHi) {
        float gd = dot(d, hi.normal);
        if (gd < 0.0) {  // moving toward the plane's far side
            float t = t0 + max(planeG(hi, o, d, t0), 0.0) / -gd;
            if (t <= t1) {
                tHit = t;
                layer = j;
            }
        }
    }
    if (j > 0 && !lo.sky && !ownLo) {
        float gd = dot(d, lo.normal);
        if (gd > 0.0) {  // coming back toward C: the plane's far side is behind the ray
            float t = t0 + max(-planeG(lo, o, d, t0), 0.0) / gd;
            if (t <= t1 && t < tHit) {
                tHit = t;
                layer = j - 1;
            }
        }
    }
    return tHit;
}

// The crossing of the boundary ahead at t, as seen from t0. A solution before t0 means the
// coordinate never gets there (it approaches an asymptote first: the ray's own direction), so
// the boundary is never crossed; one a rounding error before t0 is the boundary the ray is on.
float aheadOf(float t, float t0) {
    if (t >= t0) return t;
    return t > t0 - 1e-5 * (1.0 + t0) ? t0 : T_INF;
}

float rayDistance(vec3 o, vec3 d, float t) { return t >= T_INF ? T_INF : length(o + t * d); }

// Exit t of the ray from the square of texels [lo, lo + size) of face f, seen from t0, and
// which axis it leaves through (0: S, 1: T).
float cellExit(vec3 o, vec3 d, int f, ivec2 lo, int size, float t0, out int axis, out float signS, out float signT) {
    vec3 M = faceM(f), S = faceS(f), T = faceT(f);
    float oM = dot(o, M), dM = dot(d, M);
    float oS = dot(o, S), dS = dot(d, S), oT = dot(o, T), dT = dot(d, T);
    signS = dS * oM - oS * dM;
    signT = dT * oM - oT * dM;
    float N = float(uProbeSize);
    float tS = T_INF, tT = T_INF;
    if (signS != 0.0) {
        // Cell boundaries k * 2^l * 2 / N - 1 are exact in float for power-of-two N, so coarse
        // and fine levels agree on them bit for bit.
        float bnd = float(signS > 0.0 ? lo.x + size : lo.x) * 2.0 / N - 1.0;
        float den = dS - bnd * dM;
        if (den != 0.0) tS = aheadOf((bnd * oM - oS) / den, t0);
    }
    if (signT != 0.0) {
        float bnd = float(signT > 0.0 ? lo.y + size : lo.y) * 2.0 / N - 1.0;
        float den = dT - bnd * dM;
        if (den != 0.0) tT = aheadOf((bnd * oM - oT) / den, t0);
    }
    axis = tS <= tT ? 0 : 1;
    return min(tS, tT);
}

// Steps texel (f, ij) to its neighbour across the boundary the ray crosses at t along `axis`
// (0: S, 1: T) in the direction signS / signT; past the face's edge, onto the adjacent face,
// whose major axis is the (signed) axis of the edge crossed. Returns true on a face change.
bool stepTexel(vec3 o, vec3 d, float t, int axis, float signS, float signT, inout int f, inout ivec2 ij) {
    int N = uProbeSize;
    if (axis == 0) ij.x += signS > 0.0 ? 1 : -1;
    else ij.y += signT > 0.0 ? 1 : -1;
    if (ij.x >= 0 && ij.x < N && ij.y >= 0 && ij.y < N) return false;
    vec3 edge = axis == 0 ? (signS > 0.0 ? faceS(f) : -faceS(f)) : (signT > 0.0 ? faceT(f) : -faceT(f));
    f = faceOfAxis(edge);
    ij = texelOf(faceCoords(f, o + t * d));
    return true;
}

float rayMinDistance(vec3 o, vec3 d, float t0, float t1) {
    float tc = -dot(o, d);  // closest approach to C (unit d)
    if (tc > t0 && tc < t1) return length(o + tc * d);
    return min(rayDistance(o, d, t0), rayDistance(o, d, t1));
}

// The ray's interval changed on the boundary into texel (f, ij), from jPrev in the previous
// texel P (at pf / pij) to j: did it cross a continuous surface there? The layers of this texel
// the ray now lies on the other side of, [min(j, jPrev), max(j, jPrev)), are each matched with
// P's layers on the side the ray came from (those it was in front of when it moves away from C,
// those it was behind when it comes back), nearest to the interval first: where a nearer
// surface starts or ends, one surface has different layer indices in the two texels. The hit
// is the continuous match nearest the ray's distance. prevMode as walkTexel's (0 or 2: the
// previous texel's bounding layers are in prevLo / prevHi); `crossed` is locate()'s, this
// texel's layer `crossedLayer`, already fetched.
bool crossedOnBoundary(int probe, int f, ivec2 ij, int pf, ivec2 pij, int prevMode, int j, int jPrev, TexelPlane prevLo,
                       TexelPlane prevHi, TexelPlane crossed, int crossedLayer, vec3 o, vec3 d, float t0,
                       out TexelPlane hitPlane, out int hitLayer, inout uint fetches) {
    vec3 w = normalize(o + t0 * d);
    float r = length(o + t0 * d);
    hitPlane = noSurface();
    hitLayer = -1;
    float best = T_INF;
    bool away = j > jPrev;
    for (int q = min(j, jPrev); q < max(j, jPrev); ++q) {
        TexelPlane x = q == crossedLayer ? crossed : fetchLayer(probe, q, f, ij, fetches);
        if (x.sky) break;
        bool match = prevMode == 2;  // entered mid-texel: the texel itself was before
        // Away from C: P's layers jPrev, jPrev + 1, ... ; back toward C: jPrev - 1, jPrev - 2, ...
        for (int k = 0; !match && k < uProbeLayers; ++k) {
            int l = away ? jPrev + k : jPrev - 1 - k;
            if (l < 0 || l >= uProbeLayers) break;
            TexelPlane y = prevMode == 0 && l == jPrev ? prevHi
                         : prevMode == 0 && l == jPrev - 1 ? prevLo
                         : fetchLayer(probe, l, pf, pij, fetches);
            if (y.sky) break;
            match = continuousAcross(y, x, w);
        }
        if (!match) continue;
        float gap = abs(planeDepth(x, w) - r);
        if (gap < best) {
            best = gap;
            hitPlane = x;
            hitLayer = q;
        }
    }
    return hitLayer >= 0;
}

// The silhouette rule on the side of the empty texels, on layer 0 (the ray in front of
// everything the probe stored). Texel (f, ij), e its layer 0, holds no surface but a neighbour
// in the face does: that surface's true edge runs somewhere between the two centres, so it may
// reach into this texel. What a ray that goes through the plane of such a neighbour's layer 0,
// away from C, within this texel (t in [t0, tEnd]) met there, the texel's sub-samples say
// (coverAt): the surface (a hit on that plane, returned with the neighbour's texel, whose
// radiance it has), free space (nothing: the ray goes on), or not known (PROBE_UNKNOWN). This
// is what catches a ray that runs along the sky side of a wall's top edge and dips into a
// texel whose centre sees sky but whose corner holds the wall. The hierarchy lowers such a
// texel's minimum to those planes' depth over it, so the walk never skips a texel where this
// rule would answer. As onSilhouette, only the half of the texel toward a neighbour is where
// its surface may reach; the nearest crossing that is not free space decides. Returns -1
// where there is none.
int besideSurface(int probe, int f, ivec2 ij, TexelPlane e, vec3 o, vec3 d, float t0, float tEnd, out float tHit,
                  out TexelPlane hitPlane, out ivec2 hitTexel, inout uint fetches) {
    int N = uProbeSize;
    int r = -1;
    tHit = T_INF;
    hitPlane = noSurface();
    hitTexel = ij;
    for (int k = 0; k < 4; ++k) {
        if ((e.beside & (1u << uint(k))) == 0u) continue;
        ivec2 q = besideStep(k);
        ivec2 n = ij + q;
        if (n.x < 0 || n.y < 0 || n.x >= N || n.y >= N) continue;  // the flags look within the face only
        TexelPlane nb = fetchLayer(probe, 0, f, n, fetches);
        if (nb.sky) continue;
        float gd = dot(d, nb.normal);
        if (gd == 0.0) continue;  // runs parallel to it
        float tg = t0 - planeG(nb, o, d, t0) / gd;
        if (tg < t0 || tg > tEnd || tg >= tHit) continue;
        vec2 pos = (faceCoords(f, o + tg * d) * 0.5 + 0.5) * float(N) - vec2(ij);
        if (dot(pos - 0.5, vec2(q)) < 0.0) continue;
        int c = coverAt(e.cover, q, pos);
        if (c == COVER_FREE) continue;
        // Coming back toward C the ray meets the surface's far side: it got behind the plane
        // past an edge (a silhouette it came through), where the texels do not say what it met.
        r = c == COVER_HIT && gd < 0.0 ? PROBE_HIT : PROBE_UNKNOWN;
        tHit = tg;
        hitPlane = nb;
        hitTexel = n;
    }
    return r;
}

// Texel (f, ij) of the walk at the finest level, entered at t0 and left at t1, the ray coming
// from interval j out of texel (prevFace, prevTexel). prevMode says where that texel's layers
// are: 0 its bounding ones in lo / hi (the texel walk), 1 none yet (after a skip: fetched only
// when the interval changed), 2 none at all (entered mid-texel, at a cell's minimum: the
// texel itself was before).
// Returns PROBE_HIT_TO_CHECK (at o + tHit d), PROBE_HIT (a neighbour's surface found by
// besideSurface, in texel hitTexel, checked already) or PROBE_UNKNOWN when the walk ends here,
// -1 to go on; j, lo and hi become this texel's.
int walkTexel(int probe, int f, ivec2 ij, vec3 o, vec3 d, float t0, float t1, bool first, int prevMode, int prevFace,
              ivec2 prevTexel, inout int j, inout TexelPlane lo, inout TexelPlane hi, out float tHit, out int hitLayer,
              out TexelPlane hitPlane, out ivec2 hitTexel, inout uint fetches) {
    int jPrev = j;
    TexelPlane prevLo = lo, prevHi = hi;
    TexelPlane crossed;
    int crossedLayer;
    bool ownLo, ownHi;
    j = locate(probe, f, ij, o, d, t0, first ? 0 : jPrev, first, lo, hi, crossed, crossedLayer, ownLo, ownHi, fetches);
    tHit = t0;
    hitLayer = -1;
    hitPlane = noSurface();
    hitTexel = ij;
    if (!first && j != jPrev) {
        // The interval changed: the previous texel's bounding layers are needed (after a skip
        // they were not fetched: two fetches, only here).
        if (prevMode == 1) {
            prevLo = jPrev > 0 ? fetchLayer(probe, jPrev - 1, prevFace, prevTexel, fetches) : noSurface();
            prevHi = jPrev < uProbeLayers ? fetchLayer(probe, jPrev, prevFace, prevTexel, fetches) : noSurface();
            prevMode = 0;
        }
        if (crossedOnBoundary(probe, f, ij, prevFace, prevTexel, prevMode, j, jPrev, prevLo, prevHi, crossed, crossedLayer, o, d,
                              t0, hitPlane, hitLayer, fetches))
            return PROBE_HIT_TO_CHECK;  // at t0 = tHit
    }
    if (!usable(j, lo, hi)) {
        // Into a solid interval across the boundary: the ray met the surface on the side it came
        // from (in front of it when moving away from C, behind it when coming back), or passed
        // beside that surface's silhouette, which the texel centres do not place. The former is
        // the candidate hit (walkEndsAt).
        if (probeWhy == PROBE_WHY_SOLID && !first && j != jPrev) {
            hitLayer = j > jPrev ? j - 1 : j;
            hitPlane = j > jPrev ? lo : hi;
        }
        return PROBE_UNKNOWN;
    }
    int layer;
    float t = crossingIn(j, lo, hi, ownLo, ownHi, o, d, t0, t1, layer);
    if (!first && prevMode != 2 && j != jPrev) {
        // A silhouette: the surfaces that bounded the ray's interval in the previous texel end
        // at this boundary, but only as far as the rasterizer sampled them. Past their last
        // sample they may go on for part of a texel, receding at a grazing angle (a curved
        // band seen edge-on): a ray that crosses such a plane's extension inside this texel
        // may have hit it. Not decidable from the layers: unknown.
        vec3 w = normalize(o + t0 * d);
        float tEnd = layer >= 0 ? t : t1;
        for (int k = 0; k < 2; ++k) {
            TexelPlane ghost = k == 0 ? prevLo : prevHi;
            if (ghost.sky || (k == 0 && jPrev == 0) || continuousAcross(ghost, lo, w) || continuousAcross(ghost, hi, w)) continue;
            float gd = dot(d, ghost.normal);
            if (gd == 0.0) continue;
            float tg = t0 - planeG(ghost, o, d, t0) / gd;
            if (tg >= t0 && tg <= tEnd) {
                probeWhy = PROBE_WHY_RECEDING;
                return PROBE_UNKNOWN;
            }
        }
    }
    if (hi.beside != 0u) {  // only on layer 0: j = 0 and the texel empty
        float tb;
        TexelPlane pb;
        ivec2 nb;
        int rb = besideSurface(probe, f, ij, hi, o, d, t0, layer >= 0 ? t : t1, tb, pb, nb, fetches);
        if (rb == PROBE_UNKNOWN) {
            probeWhy = PROBE_WHY_BESIDE;
            tHit = tb;  // the crossing the sub-samples do not decide: a candidate (walkEndsAt)
            hitLayer = 0;
            hitPlane = pb;
            hitTexel = nb;
            return PROBE_UNKNOWN;
        }
        // The hidden rule: a sub-sample met a surface no texel centre holds at this distance
        // from C; a ray that gets that far inside the texel may meet it (r is convex in t: its
        // maximum over the passage is at an end).
        float tOut = rb == PROBE_HIT ? tb : layer >= 0 ? t : t1;
        if (max(rayDistance(o, d, t0), rayDistance(o, d, tOut)) >= probeHiddenDepth(hi.cover)) {
            probeWhy = PROBE_WHY_HIDDEN;
            return PROBE_UNKNOWN;
        }
        if (rb == PROBE_HIT) {
            tHit = tb;
            hitLayer = 0;
            hitPlane = pb;
            hitTexel = nb;
            return PROBE_HIT;
        }
    }
    if (layer < 0) return -1;
    tHit = t;
    hitLayer = layer;
    hitPlane = layer == j ? hi : lo;
    return PROBE_HIT_TO_CHECK;
}

// How a walk that ended with walkTexel's answer r at texel (f, ij) ends: the silhouette rule
// for a hit, and a hit past tLimit is the nearer exact hit's.
ProbeResult walkEndsAt(int probe, int r, float tHit, TexelPlane hitPlane, int hitLayer, int f, ivec2 ij, ivec2 hitTexel, vec3 o,
                       vec3 d, float tLimit, inout uint fetches) {
    bool nearest = r == PROBE_HIT;  // besideSurface's: a neighbour's surface reaching into an empty texel
    if (r == PROBE_HIT_TO_CHECK)
        r = onSilhouette(probe, hitLayer, f, ij, hitPlane, o + tHit * d, d, tHit, nearest, fetches) ? PROBE_UNKNOWN : PROBE_HIT;
    if (r == PROBE_HIT && tHit > tLimit) return probeResult(PROBE_BEYOND, tLimit, hitPlane, hitLayer, f, ij);
    ProbeResult res = probeResult(r, tHit, hitPlane, hitLayer, f, hitTexel);
    res.nearest = nearest && r == PROBE_HIT;
    // A hit at a silhouette, one the planes place no better than PROBE_HIT_PRECISION, the entry of
    // a solid interval, or a neighbour's surface beside an edge against the sky that the
    // sub-samples do not decide: what the probe would answer if its texels were finer.
    res.candidate = r == PROBE_UNKNOWN && hitLayer >= 0 && tHit > 0.0 && tHit <= tLimit &&
                    (probeWhy == PROBE_WHY_SILHOUETTE || probeWhy == PROBE_WHY_PRECISION || probeWhy == PROBE_WHY_SOLID ||
                     probeWhy == PROBE_WHY_BESIDE);
    return res;
}

// After the last texel: the ray's direction from C no longer changes. It leaves the scene
// when it is behind every surface of a texel that holds fewer than K.
ProbeResult walkEnds(float tLimit, int j, TexelPlane hi, TexelPlane lo, int f, ivec2 ij) {
    if (j < uProbeLayers && hi.sky) return leaves(tLimit, f, ij);
    probeWhy = PROBE_WHY_BEHIND_LAYERS;
    return probeResult(PROBE_UNKNOWN, T_INF, lo, j - 1, f, ij);
}

#ifdef CUBETRACE_LINEAR
#ifndef LINEAR_STEPS
#define LINEAR_STEPS 256
#endif
#define LINEAR_SECANT_ITERATIONS 4

// cubetrace-linear: the thesis' basic method — LINEAR_STEPS fixed steps in t up to where the
// ray leaves the probe's far sphere, the interval the sample lies in (the layers of the texel
// under it) at each, then secant refinement between the last sample in the old interval and
// the first in the new one, and the same continuity rule between the two texels that bracket
// the change: a continuous surface is a hit, a silhouette lets the ray go on.
ProbeResult traceProbe(int probe, vec3 origin, vec3 dir, float tLimit, inout uint fetches) {
    vec3 o = origin - probes[probe].center.xyz;
    float far = probes[probe].center.w;
    float b = dot(o, dir), c = dot(o, o) - far * far;
    float tMax = -b + sqrt(max(b * b - c, 0.0));
    vec3 p0 = dot(o, o) > 0.0 ? o : dir;
    int f = faceOf(p0);
    ivec2 ij = texelOf(faceCoords(f, p0));
    TexelPlane lo, hi, crossed;
    int crossedLayer;
    bool ownLo, ownHi;
    int j = locate(probe, f, ij, o, dir, 0.0, 0, true, lo, hi, crossed, crossedLayer, ownLo, ownHi, fetches);
    if (!usable(j, lo, hi)) return probeResult(PROBE_UNKNOWN, 0.0, lo, j - 1, f, ij);
    float tPrev = 0.0;
    float dt = max(tMax, 0.0) / float(LINEAR_STEPS);
    for (int k = 1; k <= LINEAR_STEPS; ++k) {
        float t = float(k) * dt;
        if (t > tLimit) return probeResult(PROBE_BEYOND, tLimit, noSurface(), -1, f, ij);
        vec3 p = o + t * dir;
        f = faceOf(p);
        ij = texelOf(faceCoords(f, p));
        TexelPlane nLo, nHi;
        int jn = locate(probe, f, ij, o, dir, t, j, false, nLo, nHi, crossed, crossedLayer, ownLo, ownHi, fetches);
        if (jn == j || crossedLayer < 0) {
            if (!usable(jn, nLo, nHi)) return probeResult(PROBE_UNKNOWN, t, nLo, jn - 1, f, ij);
            j = jn;
            lo = nLo;
            hi = nHi;
            tPrev = t;
            continue;
        }
        // The interval changed in (tPrev, t]: refine with the secant rule on the planes of the
        // layer the ray was next to (sa) and the one it is now on the other side of (sb).
        TexelPlane sa = jn > j ? hi : lo, sb = crossed;
        int lb = crossedLayer, fb = f;
        ivec2 ijb = ij;
        float ta = tPrev, tb = t;
        for (int it = 0; it < LINEAR_SECANT_ITERATIONS; ++it) {
            float ga = planeG(sa, o, dir, ta), gb = planeG(sb, o, dir, tb);
            float tm = ga == gb ? 0.5 * (ta + tb) : clamp(ta + (tb - ta) * ga / (ga - gb), ta, tb);
            vec3 pm = o + tm * dir;
            int fm = faceOf(pm);
            ivec2 ijm = texelOf(faceCoords(fm, pm));
            TexelPlane mLo, mHi, mCrossed;
            int mLayer;
            bool mOwnLo, mOwnHi;
            int jm = locate(probe, fm, ijm, o, dir, tm, j, false, mLo, mHi, mCrossed, mLayer, mOwnLo, mOwnHi, fetches);
            if (jm == j) {
                ta = tm;
                sa = jn > j ? mHi : mLo;
            } else if (mLayer >= 0) {
                tb = tm;
                sb = mCrossed;
                lb = mLayer;
                fb = fm;
                ijb = ijm;
            } else {
                break;
            }
        }
        float ga = planeG(sa, o, dir, ta), gb = planeG(sb, o, dir, tb);
        float tHit = ga == gb ? tb : clamp(ta + (tb - ta) * ga / (ga - gb), ta, tb);
        if (continuousAcross(sa, sb, normalize(o + tHit * dir))) {
            bool nearest;
            if (onSilhouette(probe, lb, fb, ijb, sb, o + tHit * dir, dir, tHit, nearest, fetches))
                return probeResult(PROBE_UNKNOWN, tHit, sb, lb, fb, ijb);
            if (tHit > tLimit) return probeResult(PROBE_BEYOND, tLimit, noSurface(), -1, fb, ijb);
            ProbeResult res = probeResult(PROBE_HIT, tHit, sb, lb, fb, ijb);
            res.nearest = nearest;
            return res;
        }
        // A silhouette between the samples: the ray goes on in its new interval.
        if (!usable(jn, nLo, nHi)) return probeResult(PROBE_UNKNOWN, t, nLo, jn - 1, f, ij);
        j = jn;
        lo = nLo;
        hi = nHi;
        tPrev = t;
    }
    return walkEnds(tLimit, j, hi, lo, f, ij);
}

#elif defined(CUBETRACE_HIER)

// RGBA32UI per layer j, floats as bits: (layer j's min, ±layer j - 1's max, layer j's plane
// bound h, its key; combinePlanes), an atlas of levels >= 1 (hierarchyCell).
layout(binding = 5, rgba32ui) uniform readonly uimage2DArray uProbeHierarchy;
uniform int uHierarchyLevels;                               // log2(N) + 1

// cubetrace: the texel walk over the min/max hierarchy, Hi-Z style. In interval j a cell can
// hold no crossing when, over the ray's whole passage through it, the ray's distance from C
// stays below layer j's minimum and above layer j - 1's maximum (r is convex in t: its
// maximum is at an end, its minimum at an end or at the closest approach), and no texel of
// the cell has a solid interval j: skip it and climb; so can a cell whose layer j lies on
// planes of one normal when the ray stays in front of the nearest of them (its plane bound).
// Otherwise first advance to where r reaches layer j's minimum or the ray that plane, then
// descend. At the finest level the same texel step as
// cubetrace-dda. Same answers, far fewer fetches.
ProbeResult traceProbe(int probe, vec3 origin, vec3 dir, float tLimit, inout uint fetches) {
    vec3 o = origin - probes[probe].center.xyz;
    float tOut = contentExit(origin, dir);  // nothing to cross past it
    int N = uProbeSize;
    int top = uHierarchyLevels - 1;
    vec3 p0 = dot(o, o) > 0.0 ? o : dir;
    int f = faceOf(p0);
    ivec2 ij = texelOf(faceCoords(f, p0));
    TexelPlane lo = noSurface(), hi = noSurface();
    int j = 0;  // at the origin: interval 0 until the origin's texel says otherwise
    int prevMode = 1;
    int prevFace = f;
    ivec2 prevTexel = ij;
    bool first = true;
    float t0 = 0.0;
#ifdef SELF_PROBE
    // The origin's own texel first, as the texel walk has it: there the side of the mirror the
    // ray leaves is the side it moves to (originG), which no cell's bounds know; skipped or
    // entered as part of a coarse cell, the ray could start on the other side of that plane.
    int lvl = 0;
#else
    int lvl = top;  // start at the coarsest level of the face
#endif
    int maxSteps = 16 * N + 64;
    int end = -1;  // walkTexel's answer where the loop ended on one (f, ij: that texel)
    float endT = 0.0;
    TexelPlane endPlane = noSurface();
    int endLayer = -1;
    ivec2 endTexel = ivec2(0);
    // Two loops, the hierarchy's steps inside the texel steps: a software rasterizer runs the
    // body of an if for every lane of a SIMD batch, so with one loop and an if per level each
    // hierarchy step also paid for a texel step; a loop no lane is in costs it nothing.
    int step = 0;
    while (step < maxSteps) {
        while (lvl > 0 && step < maxSteps) {
            ++step;
            if (t0 > tLimit) return probeResult(PROBE_BEYOND, tLimit, noSurface(), -1, f, ij);
            if (t0 >= tOut) return leaves(tLimit, f, ij);
            int size = 1 << lvl;
            ivec2 cell = ij >> lvl;
            ivec2 lo2 = cell * size;
            // Layer j's min and layer j - 1's max (negated: interval j is solid somewhere in it),
            // and layer j's plane bound.
            uvec4 cellBits = imageLoad(uProbeHierarchy, ivec3(hierarchyCell(cell, lvl), probeSlice(probe, j, f)));
            ++fetches;
            ++probeHierarchyFetches;
            vec2 mmHi = uintBitsToFloat(cellBits.xy);
            float maxLo = abs(mmHi.y);
            bool solid = mmHi.y < 0.0;
            int axis;
            float signS, signT;
            float tc1 = cellExit(o, dir, f, lo2, size, t0, axis, signS, signT);
            // Only the passage up to tOut counts: past it there is nothing to cross.
            float tc = min(tc1, tOut);
            float r0 = rayDistance(o, dir, t0), r1 = rayDistance(o, dir, tc);
            bool clearBelow = j == 0 || rayMinDistance(o, dir, t0, tc) > maxLo;
            bool skip = !solid && clearBelow && max(r0, r1) < mmHi.x;
            // Or in front of the plane all of layer j in the cell lies on (a point's error in
            // float is far below 1e-5 of its distance from C; the bound is rounded down too).
            bool onePlane = !solid && (cellBits.w & 1u) != 0u;
            vec3 pm = vec3(0.0);
            float ph = 0.0, g0 = 0.0;
            if (onePlane) {
                pm = planeKeyDirection(cellBits.w);
                ph = uintBitsToFloat(cellBits.z);
                g0 = dot(o + t0 * dir, pm) + 1e-5 * r0;
                skip = skip || (clearBelow && tc < T_INF && g0 < ph && dot(o + tc * dir, pm) + 1e-5 * r1 < ph);
            }
            if (skip) {
                // Wholly inside interval j everywhere in the cell: skip it.
                if (tc1 > tOut) return leaves(tLimit, f, ij);
                prevFace = f;
                prevTexel = clamp(texelOf(faceCoords(f, o + tc1 * dir)), lo2, lo2 + size - 1);
                prevMode = 1;
                first = false;
                t0 = tc1;
                ivec2 next = texelOf(faceCoords(f, o + t0 * dir));
                if (axis == 0) next.x = signS > 0.0 ? lo2.x + size : lo2.x - 1;
                else next.y = signT > 0.0 ? lo2.y + size : lo2.y - 1;
                next = axis == 0 ? ivec2(next.x, clamp(next.y, lo2.y, lo2.y + size - 1)) : ivec2(clamp(next.x, lo2.x, lo2.x + size - 1), next.y);
                if (next.x < 0 || next.x >= N || next.y < 0 || next.y >= N) {
                    vec3 edge = axis == 0 ? (signS > 0.0 ? faceS(f) : -faceS(f)) : (signT > 0.0 ? faceT(f) : -faceT(f));
                    f = faceOfAxis(edge);
                    ij = texelOf(faceCoords(f, o + t0 * dir));
                    // A new face: one level above the cell just skipped. The cells beside the
                    // edge are of that scale; the face's top cell, which the walk took before,
                    // cost one fetch a level on the way down (2026-12-18: 0.4 fetches a ray).
                    lvl = min(top, lvl + 1);
                } else {
                    // Climb only when the edge crossed is also the parent cell's edge, and two
                    // levels when it is the grandparent's edge too (descents take two, below).
                    if (lvl < top && (next >> (lvl + 1)) != (cell >> 1))
                        lvl += lvl + 1 < top && (next >> (lvl + 2)) != (cell >> 2) ? 2 : 1;
                    ij = next;
                }
                continue;
            }
            // Nothing on layer j anywhere in the cell, and the ray stays in it for good: it
            // leaves the scene.
            if (!solid && clearBelow && mmHi.x >= T_INF && tc1 >= T_INF) return leaves(tLimit, f, ij);
            // Advance to where the ray's distance reaches layer j's minimum, or to just before
            // it reaches the cell's plane bound (nothing of layer j in the cell is nearer),
            // whichever is further, then look closer.
            float tAdv = t0;
            bool toPlane = false;
            if (!solid && r0 < mmHi.x && mmHi.x < T_INF) {
                float b = dot(o, dir), c = dot(o, o) - mmHi.x * mmHi.x;
                tAdv = -b + sqrt(max(b * b - c, 0.0));  // r rises through the minimum here
            }
            if (onePlane && g0 < ph && dot(dir, pm) > 0.0) {
                float tPlane = t0 + 0.999 * (ph - g0) / dot(dir, pm);
                if (tPlane > tAdv && tPlane < tc1 && dot(o + tPlane * dir, pm) + 1e-5 * rayDistance(o, dir, tPlane) < ph) {
                    tAdv = tPlane;
                    toPlane = true;
                }
            }
            if (tAdv > t0 && tAdv < tc1 && (j == 0 || rayMinDistance(o, dir, t0, tAdv) > maxLo)) {
                t0 = tAdv;
                ij = clamp(texelOf(faceCoords(f, o + t0 * dir)), lo2, lo2 + size - 1);
                first = false;
                prevMode = 2;
            } else {
                toPlane = false;  // not advanced
            }
            // Down two levels, not one: where a cell fails, its child along the ray mostly
            // fails too (a ray near a surface fails at every level down to it), and a
            // grandchild's bound holds wherever its grandparent's does. Fewer fetches for the
            // same answers: planar 38.9 -> 30.5 a ray, sphere-room 17.0 -> 13.6 (with the
            // climbs and face entries above; bench/RESULTS.md, 2026-12-18). Straight to the
            // texels where the ray now stands just before the cell's plane: it meets that
            // plane within a texel or two, where a flat surface's texels are (sphere-room
            // 11.6 -> 9.5 fetches a ray, orbit 5.3 -> 4.1; bench/RESULTS.md, 2026-12-22).
            lvl = toPlane ? 0 : max(lvl - 2, 0);
        }
        if (lvl > 0) break;  // the step limit
        ++step;
        if (t0 > tLimit) return probeResult(PROBE_BEYOND, tLimit, noSurface(), -1, f, ij);
        if (t0 >= tOut) return leaves(tLimit, f, ij);
        // Finest level: the texel walk's step.
        int axis;
        float signS, signT;
        float t1 = cellExit(o, dir, f, ij, 1, t0, axis, signS, signT);
        float tHit;
        int hitLayer;
        TexelPlane hitPlane;
        ivec2 hitTexel;
        // Only up to tLimit: past it the reflector is met first, whatever the texel's rules say.
        int r = walkTexel(probe, f, ij, o, dir, t0, min(min(t1, tOut), tLimit), first, prevMode, prevFace, prevTexel, j, lo, hi, tHit,
                          hitLayer, hitPlane, hitTexel, fetches);
        if (r >= 0) {
            end = r;
            endT = tHit;
            endPlane = hitPlane;
            endLayer = hitLayer;
            endTexel = hitTexel;
            break;
        }
        if (t1 > tLimit) return probeResult(PROBE_BEYOND, tLimit, noSurface(), -1, f, ij);
        if (t1 >= tOut && tOut < T_INF) return leaves(tLimit, f, ij);  // out of the contents' box
        if (t1 >= T_INF) return walkEnds(tLimit, j, hi, lo, f, ij);
        prevMode = 0;
        prevFace = f;
        prevTexel = ij;
        first = false;
        t0 = t1;
        ivec2 old = ij;
        if (stepTexel(o, dir, t0, axis, signS, signT, f, ij)) lvl = min(top, 2);  // a new face, beside a surface
        else if (top > 0 && (ij >> 1) != (old >> 1)) lvl = 1;          // a new level-1 cell: try skipping again
    }
    if (end < 0) {
        probeWhy = PROBE_WHY_STEPS;
        return probeResult(PROBE_UNKNOWN, t0, lo, j - 1, f, ij);
    }
    return walkEndsAt(probe, end, endT, endPlane, endLayer, f, ij, endTexel, o, dir, tLimit, fetches);
}

#else  // the exact texel walk (cubetrace-dda)

// cubetrace-dda: visits every texel the ray passes, in order, exactly once (across face edges
// too), applying the texel step in each over the exact t interval the ray spends in it.
ProbeResult traceProbe(int probe, vec3 origin, vec3 dir, float tLimit, inout uint fetches) {
    vec3 o = origin - probes[probe].center.xyz;
    float tOut = contentExit(origin, dir);  // nothing to cross past it
    int N = uProbeSize;
    vec3 p0 = dot(o, o) > 0.0 ? o : dir;
    int f = faceOf(p0);
    ivec2 ij = texelOf(faceCoords(f, p0));
    TexelPlane lo = noSurface(), hi = noSurface();
    int j = 0;
    int prevFace = f;
    ivec2 prevTexel = ij;
    bool first = true;
    float t0 = 0.0;
    // A ray crosses each face's N + N boundaries at most once per face it visits, and visits
    // at most 4 faces (a line sees at most half the sphere of directions plus the start).
    int maxSteps = 8 * N + 8;
    int end = -1;  // walkTexel's answer where the loop ended on one (f, ij: that texel)
    float endT = 0.0;
    TexelPlane endPlane = noSurface();
    int endLayer = -1;
    ivec2 endTexel = ivec2(0);
    for (int step = 0; step < maxSteps; ++step) {
        int axis;
        float signS, signT;
        float t1 = cellExit(o, dir, f, ij, 1, t0, axis, signS, signT);
        if (t0 > tLimit) return probeResult(PROBE_BEYOND, tLimit, noSurface(), -1, f, ij);
        if (t0 >= tOut) return leaves(tLimit, f, ij);
        float tHit;
        int hitLayer;
        TexelPlane hitPlane;
        ivec2 hitTexel;
        // Only up to tLimit, as the hierarchical walk.
        int r = walkTexel(probe, f, ij, o, dir, t0, min(min(t1, tOut), tLimit), first, 0, prevFace, prevTexel, j, lo, hi, tHit, hitLayer,
                          hitPlane, hitTexel, fetches);
        if (r >= 0) {
            end = r;
            endT = tHit;
            endPlane = hitPlane;
            endLayer = hitLayer;
            endTexel = hitTexel;
            break;
        }
        if (t1 > tLimit) return probeResult(PROBE_BEYOND, tLimit, noSurface(), -1, f, ij);
        if (t1 >= tOut && tOut < T_INF) return leaves(tLimit, f, ij);  // out of the contents' box
        if (t1 >= T_INF) return walkEnds(tLimit, j, hi, lo, f, ij);
        first = false;
        t0 = t1;
        prevFace = f;
        prevTexel = ij;
        stepTexel(o, dir, t0, axis, signS, signT, f, ij);
    }
    if (end < 0) {
        probeWhy = PROBE_WHY_STEPS;
        return probeResult(PROBE_UNKNOWN, t0, lo, j - 1, f, ij);
    }
    return walkEndsAt(probe, end, endT, endPlane, endLayer, f, ij, endTexel, o, dir, tLimit, fetches);
}
#endif

// Linear radiance the probe stored at a hit on `layer` of texel (f, ij): layer 0 bilinear
// toward the hit point (across faces), deeper layers the hit texel's own (its neighbours' same
// layer may hold another surface where a nearer one starts or ends), and so the hits the
// sub-samples of an empty texel decided (`nearest`, ProbeResult).
vec3 probeRadiance(int probe, int layer, bool nearest, vec3 worldPoint, int f, ivec2 ij, inout uint fetches) {
    ++fetches;
    if (layer <= 0 && !nearest) return textureLod(uProbeRadiance, vec4(worldPoint - probes[probe].center.xyz, float(probe)), 0.0).rgb;
    return texelFetch(uProbeRadianceLayers, ivec3(ij, probeSlice(probe, max(layer, 0), f)), 0).rgb;
}

// The material index stored with a hit (its a channel): what a mirror hit bounces with.
uint probeMaterial(int probe, int layer, int f, ivec2 ij, inout uint fetches) {
    ++fetches;
    return uint(texelFetch(uProbeRadianceLayers, ivec3(ij, probeSlice(probe, max(layer, 0), f)), 0).a + 0.5);
}
