// Tracing one ray through one probe's depth profile (DESIGN.md, "Tracing a ray through one
// probe"). The ray P(t) = O + t D is taken into probe space (o = O - C); r(t) = |o + t D|.
//
// Cube faces follow OpenGL's table (common/cube.glsl, src/passes/cube_math.h): on face f with
// major axis M_f, the face coordinates of a point p are sc = (p . S_f) / (p . M_f) and
// tc = (p . T_f) / (p . M_f), texel (i, j) = floor((sc, tc) * 0.5 + 0.5) * N. Along the ray
// each coordinate is (a + b t) / (c + e t): monotone in t, and the t where it crosses a texel
// boundary b is closed-form: t = (b (o.M) - o.S) / (D.S - b (D.M)).
//
// Finest test (shared by every variant): a texel's surface is the plane through its stored
// point (distance along the texel centre's direction) with its stored normal. With
// g(t) = (o + t D - S) . n, positive on the probe's side, the ray is in front where g > 0.
//  - inside a texel: g goes from >= 0 to < 0 -> hit at the plane crossing;
//  - at a texel boundary, in front of the previous texel's plane and behind the next one's:
//    the crossing lies on the boundary. The two planes, evaluated along the boundary
//    direction, agree to within PROBE_CONTINUITY (relative) on a continuous surface: hit at
//    the boundary, so no ray slips between two texels (watertight). Otherwise the ray passed
//    behind a depth discontinuity (a silhouette): what lies there is hidden from C -> unknown.
//  - behind the first texel's plane at the ray origin -> unknown (the origin is hidden from C);
//  - a sky texel (+inf) is always in front; entering a finite texel from a sky texel while
//    behind it is a silhouette against the sky -> unknown;
//  - the walk ends when the ray's direction from C stops changing (t -> inf): in a sky texel
//    the ray leaves the scene -> sky.
// docs/tracing.md explains the rule and its one constant.

#ifndef PROBE_CONTINUITY
#define PROBE_CONTINUITY 0.02
#endif

#define PROBE_UNKNOWN 0
#define PROBE_HIT 1
#define PROBE_SKY 2
#define PROBE_BEYOND 3  // reached tLimit (a nearer exact hit, e.g. the reflector itself) first

#define T_INF 3.0e38

layout(binding = 3) uniform samplerCubeArray uProbeRadiance;  // linear filter, seamless
layout(binding = 4) uniform sampler2DArray uProbeDistance;    // view of the cube map array: layer 6 p + f
layout(binding = 5) uniform sampler2DArray uProbeNormal;      // xyz normal facing C, w = material

struct ProbeInfo {
    vec4 center;  // xyz world centre, w = far distance (beyond every surface the probe stored)
};
layout(std430, binding = 5) readonly buffer Probes {
    ProbeInfo probes[];
};
uniform int uProbeSize;  // face resolution N

struct ProbeResult {
    int status;
    float t;       // ray parameter of the hit (world units along the unit direction)
    vec3 normal;   // stored unit normal at the hit (world space)
    uint material;
    int face;
    ivec2 texel;
};

const vec3 kFaceM[6] = vec3[6](vec3(1, 0, 0), vec3(-1, 0, 0), vec3(0, 1, 0), vec3(0, -1, 0), vec3(0, 0, 1), vec3(0, 0, -1));
const vec3 kFaceS[6] = vec3[6](vec3(0, 0, -1), vec3(0, 0, 1), vec3(1, 0, 0), vec3(1, 0, 0), vec3(1, 0, 0), vec3(-1, 0, 0));
const vec3 kFaceT[6] = vec3[6](vec3(0, -1, 0), vec3(0, -1, 0), vec3(0, 0, 1), vec3(0, 0, -1), vec3(0, -1, 0), vec3(0, -1, 0));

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

vec2 faceCoords(int f, vec3 p) { return vec2(dot(p, kFaceS[f]), dot(p, kFaceT[f])) / dot(p, kFaceM[f]); }

ivec2 texelOf(vec2 sc) { return clamp(ivec2(floor((sc * 0.5 + 0.5) * float(uProbeSize))), ivec2(0), ivec2(uProbeSize - 1)); }

// Unnormalized direction through the centre of texel (i, j) of face f.
vec3 texelDirection(int f, ivec2 ij) {
    vec2 sc = (vec2(ij) + 0.5) / float(uProbeSize) * 2.0 - 1.0;
    return kFaceM[f] + sc.x * kFaceS[f] + sc.y * kFaceT[f];
}

// One texel's reconstructed surface: the plane through S with normal n (probe space).
struct TexelPlane {
    bool sky;
    vec3 point;
    vec3 normal;
    uint material;
};

TexelPlane fetchTexel(int probe, int f, ivec2 ij, inout uint fetches) {
    TexelPlane s;
    float d = texelFetch(uProbeDistance, ivec3(ij, probe * 6 + f), 0).r;
    ++fetches;
    s.sky = isinf(d);
    s.point = vec3(0.0);
    s.normal = vec3(0.0);
    s.material = 0u;
    if (s.sky) return s;
    vec4 nm = texelFetch(uProbeNormal, ivec3(ij, probe * 6 + f), 0);
    ++fetches;
    s.point = normalize(texelDirection(f, ij)) * d;
    s.normal = normalize(nm.xyz);
    s.material = uint(nm.w + 0.5);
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
    float la = planeDepth(a, w), lb = planeDepth(b, w);
    return la < T_INF && lb < T_INF && abs(la - lb) <= PROBE_CONTINUITY * min(la, lb);
}

// The ray leaves the scene in front of everything the probe stored: sky, unless an exact hit
// (tLimit, e.g. the reflector itself) lies ahead on it.
ProbeResult leaves(float tLimit, TexelPlane s, int f, ivec2 ij);

// Whether texel (f, ij) lies on a silhouette: one of its four neighbours (across face edges
// too) does not continue its surface. Inside such a texel the true edge runs somewhere
// through the texel, so its plane may extend past the object: a hit there is not trusted.
bool onSilhouette(int probe, int f, ivec2 ij, TexelPlane s, inout uint fetches) {
    const ivec2 steps[4] = ivec2[4](ivec2(1, 0), ivec2(-1, 0), ivec2(0, 1), ivec2(0, -1));
    vec3 w0 = normalize(texelDirection(f, ij));
    for (int k = 0; k < 4; ++k) {
        // texelDirection beyond the face's edge points into the adjacent face.
        vec3 w = texelDirection(f, ij + steps[k]);
        int fn = faceOf(w);
        TexelPlane nb = fetchTexel(probe, fn, texelOf(faceCoords(fn, w)), fetches);
        if (nb.sky || !continuousAcross(s, nb, normalize(w0 + normalize(w)))) return true;
    }
    return false;
}

ProbeResult probeResult(int status, float t, TexelPlane s, int f, ivec2 ij) {
    ProbeResult r;
    r.status = status;
    r.t = t;
    r.normal = s.normal;
    r.material = s.material;
    r.face = f;
    r.texel = ij;
    return r;
}

ProbeResult leaves(float tLimit, TexelPlane s, int f, ivec2 ij) {
    return probeResult(tLimit < T_INF ? PROBE_BEYOND : PROBE_SKY, tLimit < T_INF ? tLimit : T_INF, s, f, ij);
}

// The finest test over one texel for t in [t0, t1] (t1 may be T_INF). Returns PROBE_HIT or
// PROBE_UNKNOWN when the walk ends here, -1 to go on. `prev` is the texel the ray came from.
int testTexel(int probe, int f, ivec2 ij, TexelPlane s, TexelPlane prev, bool first, vec3 o, vec3 d, float t0, float t1,
              out float tHit, inout uint fetches) {
    tHit = t0;
    if (s.sky) return -1;
#ifdef SELF_PROBE
    // --self probe: the ray leaves a mirror the probe stored. When the origin's own texel holds
    // that very surface (the origin lies on its plane, to the continuity tolerance), the walk
    // starts past the texel's footprint instead of using a bias; when it holds a nearer
    // surface, the origin is hidden from the probe and the rule below says unknown.
    if (first && isMirrorMaterial(s.material) && abs(planeG(s, o, d, t0)) <= PROBE_CONTINUITY * length(o)) return -1;
#endif
    float g0 = planeG(s, o, d, t0);
    if (g0 < 0.0) {
        if (first) return PROBE_UNKNOWN;    // the ray starts hidden from C
        if (prev.sky) return PROBE_UNKNOWN;  // silhouette against the sky
        if (!continuousAcross(prev, s, normalize(o + t0 * d))) return PROBE_UNKNOWN;
        return onSilhouette(probe, f, ij, s, fetches) ? PROBE_UNKNOWN : PROBE_HIT;
    }
    float gd = dot(d, s.normal);
    if (gd >= 0.0) return -1;  // moving away from (or along) the plane: stays in front
    float t = t0 + g0 / -gd;   // g(t) = 0
    if (t > t1) return -1;
    tHit = t;
    return onSilhouette(probe, f, ij, s, fetches) ? PROBE_UNKNOWN : PROBE_HIT;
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
    vec3 M = kFaceM[f], S = kFaceS[f], T = kFaceT[f];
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
    vec3 edge = axis == 0 ? (signS > 0.0 ? kFaceS[f] : -kFaceS[f]) : (signT > 0.0 ? kFaceT[f] : -kFaceT[f]);
    f = faceOfAxis(edge);
    ij = texelOf(faceCoords(f, o + t * d));
    return true;
}

#ifdef CUBETRACE_LINEAR
#ifndef LINEAR_STEPS
#define LINEAR_STEPS 256
#endif
#define LINEAR_SECANT_ITERATIONS 4

// Plane function of the texel the direction of p falls into.
TexelPlane texelAt(int probe, vec3 p, inout uint fetches, out int f, out ivec2 ij) {
    f = faceOf(p);
    ij = texelOf(faceCoords(f, p));
    return fetchTexel(probe, f, ij, fetches);
}

float gAt(TexelPlane s, vec3 o, vec3 d, float t) { return s.sky ? T_INF : planeG(s, o, d, t); }

// cubetrace-linear: the thesis' basic method — LINEAR_STEPS fixed steps in t up to where the
// ray leaves the probe's far sphere, the same in-front test at each sample (the plane of the
// texel under the sample), then secant refinement between the last sample in front and the
// first behind, and the same continuity rule between the two texels that bracket the crossing.
ProbeResult traceProbe(int probe, vec3 origin, vec3 dir, float tLimit, inout uint fetches) {
    vec3 o = origin - probes[probe].center.xyz;
    float far = probes[probe].center.w;
    float b = dot(o, dir), c = dot(o, o) - far * far;
    float tMax = -b + sqrt(max(b * b - c, 0.0));
    TexelPlane none;
    none.sky = true;
    int f;
    ivec2 ij;
    TexelPlane prev = texelAt(probe, length(o) > 0.0 ? o : dir, fetches, f, ij);
    float gPrev = gAt(prev, o, dir, 0.0);
    if (gPrev < 0.0) return probeResult(PROBE_UNKNOWN, 0.0, prev, f, ij);
    float tPrev = 0.0;
    float dt = max(tMax, 0.0) / float(LINEAR_STEPS);
    for (int k = 1; k <= LINEAR_STEPS; ++k) {
        float t = float(k) * dt;
        if (t > tLimit) return probeResult(PROBE_BEYOND, tLimit, none, f, ij);
        TexelPlane s = texelAt(probe, o + t * dir, fetches, f, ij);
        float g = gAt(s, o, dir, t);
        if (g >= 0.0) {
            prev = s;
            gPrev = g;
            tPrev = t;
            continue;
        }
        // Crossing in (tPrev, t]: refine with the secant rule on the texel-plane function.
        float ta = tPrev, tb = t, ga = gPrev, gb = g;
        TexelPlane sa = prev, sb = s;
        int fb = f;
        ivec2 ijb = ij;
        for (int it = 0; it < LINEAR_SECANT_ITERATIONS; ++it) {
            float tm = ga >= T_INF ? 0.5 * (ta + tb) : ta + (tb - ta) * ga / (ga - gb);
            int fm;
            ivec2 ijm;
            TexelPlane sm = texelAt(probe, o + tm * dir, fetches, fm, ijm);
            float gm = gAt(sm, o, dir, tm);
            if (gm < 0.0) {
                tb = tm;
                gb = gm;
                sb = sm;
                fb = fm;
                ijb = ijm;
            } else {
                ta = tm;
                ga = gm;
                sa = sm;
            }
        }
        float tHit = ga >= T_INF ? tb : ta + (tb - ta) * ga / (ga - gb);
        bool sameSurface = !sa.sky && (sa.point == sb.point || continuousAcross(sa, sb, normalize(o + tHit * dir)));
        if (!sameSurface || onSilhouette(probe, fb, ijb, sb, fetches)) return probeResult(PROBE_UNKNOWN, tHit, sb, fb, ijb);
        if (tHit > tLimit) return probeResult(PROBE_BEYOND, tLimit, none, fb, ijb);
        return probeResult(PROBE_HIT, tHit, sb, fb, ijb);
    }
    return prev.sky ? leaves(tLimit, prev, f, ij) : probeResult(PROBE_UNKNOWN, tMax, prev, f, ij);
}

#elif defined(CUBETRACE_HIER)

layout(binding = 6) uniform sampler2DArray uProbeHierarchy;  // RG32F min/max, mip l = 2^l texels
uniform int uHierarchyLevels;                               // log2(N) + 1

// cubetrace: the texel walk over the min/max hierarchy, Hi-Z style. A cell whose minimum
// distance the ray stays below over its whole passage through the cell (r is convex in t, so
// its maximum there is at an end) cannot hold a crossing: skip it and climb; otherwise first
// advance to where r reaches the cell's minimum, then descend. At the finest level the same
// finest test as cubetrace-dda. Same answers, far fewer fetches.
ProbeResult traceProbe(int probe, vec3 origin, vec3 dir, float tLimit, inout uint fetches) {
    vec3 o = origin - probes[probe].center.xyz;
    int N = uProbeSize;
    int top = uHierarchyLevels - 1;
    vec3 p0 = dot(o, o) > 0.0 ? o : dir;
    int f = faceOf(p0);
    ivec2 ij = texelOf(faceCoords(f, p0));
    TexelPlane prev;
    prev.sky = true;
    bool prevPending = false;  // prev is the texel at (prevFace, prevTexel), not fetched yet
    bool prevNone = false;     // entered mid-texel: there is no previous texel
    int prevFace = f;
    ivec2 prevTexel = ij;
    bool first = true;
    float t0 = 0.0;
    int lvl = top;  // start at the coarsest level of the face
    int maxSteps = 16 * N + 64;
    for (int step = 0; step < maxSteps; ++step) {
        if (t0 > tLimit) return probeResult(PROBE_BEYOND, tLimit, prev, f, ij);
        if (lvl > 0) {
            int size = 1 << lvl;
            ivec2 cell = ij >> lvl;
            ivec2 lo = cell * size;
            vec2 mm = texelFetch(uProbeHierarchy, ivec3(cell, probe * 6 + f), lvl).rg;
            ++fetches;
            int axis;
            float signS, signT;
            float tc1 = cellExit(o, dir, f, lo, size, t0, axis, signS, signT);
            float r0 = rayDistance(o, dir, t0), r1 = rayDistance(o, dir, tc1);
            if (max(r0, r1) < mm.x) {
                // Wholly in front of everything the cell holds: skip it.
                prevFace = f;
                prevTexel = clamp(texelOf(faceCoords(f, o + tc1 * dir)), lo, lo + size - 1);
                prevPending = true;
                prevNone = false;
                first = false;
                t0 = tc1;
                ivec2 next = texelOf(faceCoords(f, o + t0 * dir));
                if (axis == 0) next.x = signS > 0.0 ? lo.x + size : lo.x - 1;
                else next.y = signT > 0.0 ? lo.y + size : lo.y - 1;
                next = axis == 0 ? ivec2(next.x, clamp(next.y, lo.y, lo.y + size - 1)) : ivec2(clamp(next.x, lo.x, lo.x + size - 1), next.y);
                if (next.x < 0 || next.x >= N || next.y < 0 || next.y >= N) {
                    vec3 edge = axis == 0 ? (signS > 0.0 ? kFaceS[f] : -kFaceS[f]) : (signT > 0.0 ? kFaceT[f] : -kFaceT[f]);
                    f = faceOfAxis(edge);
                    ij = texelOf(faceCoords(f, o + t0 * dir));
                    lvl = top;  // a new face: start again at its coarsest level
                } else {
                    // Climb only when the edge crossed is also the parent cell's edge.
                    if (lvl < top && (next >> (lvl + 1)) != (cell >> 1)) ++lvl;
                    ij = next;
                }
                continue;
            }
            if (mm.x >= T_INF) {
                // Only sky in this cell, and the ray stays in it for good: it leaves the scene.
                if (tc1 >= T_INF) return leaves(tLimit, prev, f, ij);
            }
            // Advance to where the ray's distance reaches the cell's minimum (nothing in the
            // cell is nearer), then look closer.
            if (r0 < mm.x && mm.x < T_INF) {
                float b = dot(o, dir), c = dot(o, o) - mm.x * mm.x;
                float tAdv = -b + sqrt(max(b * b - c, 0.0));  // r rises through the minimum here
                if (tAdv > t0 && tAdv < tc1) {
                    t0 = tAdv;
                    ij = clamp(texelOf(faceCoords(f, o + t0 * dir)), lo, lo + size - 1);
                    first = false;
                    prevNone = true;
                    prevPending = false;
                }
            }
            --lvl;
            continue;
        }
        // Finest level: the texel walk's step.
        int axis;
        float signS, signT;
        float t1 = cellExit(o, dir, f, ij, 1, t0, axis, signS, signT);
        TexelPlane s = fetchTexel(probe, f, ij, fetches);
        if (!s.sky && !first && planeG(s, o, dir, t0) < 0.0) {
            // Behind this texel at its entry: the continuity rule needs the texel before.
            if (prevNone) prev = s;  // entered mid-texel at the cell minimum: on the surface
            else if (prevPending) prev = fetchTexel(probe, prevFace, prevTexel, fetches);
        }
        prevPending = false;
        float tHit;
        int r = testTexel(probe, f, ij, s, prev, first, o, dir, t0, t1, tHit, fetches);
        if (r >= 0) {
            if (r == PROBE_HIT && tHit > tLimit) return probeResult(PROBE_BEYOND, tLimit, s, f, ij);
            return probeResult(r, tHit, s, f, ij);
        }
        if (t1 >= T_INF) return s.sky ? leaves(tLimit, s, f, ij) : probeResult(PROBE_UNKNOWN, T_INF, s, f, ij);
        prev = s;
        prevNone = false;
        first = false;
        t0 = t1;
        ivec2 old = ij;
        if (stepTexel(o, dir, t0, axis, signS, signT, f, ij)) lvl = top;  // a new face: from its coarsest level
        else if (top > 0 && (ij >> 1) != (old >> 1)) lvl = 1;          // a new level-1 cell: try skipping again
    }
    return probeResult(PROBE_UNKNOWN, t0, prev, f, ij);
}

#else  // the exact texel walk (cubetrace-dda)

// cubetrace-dda: visits every texel the ray passes, in order, exactly once (across face edges
// too), applying the finest test in each over the exact t interval the ray spends in it.
ProbeResult traceProbe(int probe, vec3 origin, vec3 dir, float tLimit, inout uint fetches) {
    vec3 o = origin - probes[probe].center.xyz;
    int N = uProbeSize;
    vec3 p0 = dot(o, o) > 0.0 ? o : dir;
    int f = faceOf(p0);
    ivec2 ij = texelOf(faceCoords(f, p0));
    TexelPlane prev;
    prev.sky = true;
    bool first = true;
    float t0 = 0.0;
    // A ray crosses each face's N + N boundaries at most once per face it visits, and visits
    // at most 4 faces (a line sees at most half the sphere of directions plus the start).
    int maxSteps = 8 * N + 8;
    for (int step = 0; step < maxSteps; ++step) {
        int axis;
        float signS, signT;
        float t1 = cellExit(o, dir, f, ij, 1, t0, axis, signS, signT);
        if (t0 > tLimit) return probeResult(PROBE_BEYOND, tLimit, prev, f, ij);
        TexelPlane s = fetchTexel(probe, f, ij, fetches);
        float tHit;
        int r = testTexel(probe, f, ij, s, prev, first, o, dir, t0, t1, tHit, fetches);
        if (r >= 0) {
            if (r == PROBE_HIT && tHit > tLimit) return probeResult(PROBE_BEYOND, tLimit, s, f, ij);
            return probeResult(r, tHit, s, f, ij);
        }
        if (t1 >= T_INF) return s.sky ? leaves(tLimit, s, f, ij) : probeResult(PROBE_UNKNOWN, T_INF, s, f, ij);
        prev = s;
        first = false;
        t0 = t1;
        stepTexel(o, dir, t0, axis, signS, signT, f, ij);
    }
    return probeResult(PROBE_UNKNOWN, t0, prev, f, ij);
}
#endif

// Linear radiance the probe stored toward the hit (bilinear, across faces).
vec3 probeRadiance(int probe, vec3 worldPoint, inout uint fetches) {
    ++fetches;
    return textureLod(uProbeRadiance, vec4(worldPoint - probes[probe].center.xyz, float(probe)), 0.0).rgb;
}
