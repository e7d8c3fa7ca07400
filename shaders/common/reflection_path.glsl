// One reflected path for a mirror pixel through the probes: the shared core of the fragment
// and compute paths of the cubetrace methods (methods/cubetrace.cpp).
//
// Per segment: the reflector is tested exactly first (SELF_EXACT: the mirrors' own BVH, root
// uMirrorRoot; the probes then store no mirror; skipped on the first segment where the
// self-test bound proves it misses), and the probes answer for the rest of the
// scene, nearest probe to the segment's origin first; the first hit or sky wins (an answer
// that meets its surface from behind only when a second probe gives it too: fromBehind), a
// nearer mirror hit wins over any probe answer and bounces. With SELF_PROBE, mirrors are in the
// probes (but for probes inside them) and a hit on a mirror texel bounces with the stored
// normal. A segment no probe can decide is unresolved and handled by UNRESOLVED_POLICY:
// 0 envmap fill, 1 flag colour, 2 exact (traced through the whole scene's BVH, root 0, from
// there on, so the image is exact).
#include "common/shading.glsl"
#include "common/rays.glsl"
#include "common/bvh.glsl"
#include "common/surface_textures.glsl"
#include "common/probe_trace.glsl"

#ifndef UNRESOLVED_POLICY
#define UNRESOLVED_POLICY 2
#endif
// Bytes one counted probe fetch reads (kProbeTexelBytes, src/passes/probes.h).
#ifndef PROBE_TEXEL_BYTES
#error "reflection_path.glsl needs PROBE_TEXEL_BYTES (kProbeTexelBytes)"
#endif
#ifndef PROBE_HIERARCHY_TEXEL_BYTES
#error "reflection_path.glsl needs PROBE_HIERARCHY_TEXEL_BYTES (kProbeHierarchyTexelBytes)"
#endif
// Probes a path may try (kMaxProbes, include/cubetrace/renderer.h: the host refuses more),
// nearest first, with a 32-bit mask of those tried.
#ifndef MAX_PROBES
#error "reflection_path.glsl needs MAX_PROBES (kMaxProbes)"
#endif

uniform int uBounces;      // mirror surfaces a path may reflect off, the G-buffer's included
uniform int uMirrorRoot;   // root of the mirrors' BVH in the shared BVH buffers (-1: none)
// The self-test bound (src/methods/self_test_bound.h): the scene's one mirror mesh when it is
// convex (kind 1) or flat (kind 2), -1 otherwise; the margin dot(dir, n) must exceed. Kind 3:
// a grid of cells over the mirrors, each with the dot(dir, n) a ray leaving a mirror point in
// it must exceed (uSelfCells, cell (x, y, z) at (z Y + y) X + x).
uniform int uSelfBoundMesh = -1;
uniform int uSelfBoundKind = 0;
uniform float uSelfBoundMargin = 2.0;
uniform vec3 uSelfCellsMin = vec3(0.0);
uniform float uSelfCellSize = 1.0;
uniform ivec3 uSelfCellCount = ivec3(0);
uniform mat4 uSelfCellsFromWorld = mat4(1.0);  // SelfTestBound::cellsFromWorld
layout(std430, binding = 7) readonly buffer SelfCells {
    float selfCells[];
};
layout(binding = 7) uniform usampler2D uGBufferIds;  // x = mesh + 1
// Bytes selfTestSkippable read (a cell: 4), counted with the ray's (tracePath).
uint selfBoundBytes = 0u;

// Whether the first segment, leaving the G-buffer's mirror at pixel px (position p, normal n, w
// as the G-buffer writes it) in direction dir, provably meets no mirror: the exact self-test
// is skipped. Convex and cells: only from the mesh's own outer side (a normal not turned
// around).
bool selfTestSkippable(ivec2 px, vec3 p, vec4 n, vec3 dir) {
    if (uSelfBoundKind == 3) {
        if (n.w > 1.5) return false;
        vec3 q = (uSelfCellsFromWorld * vec4(p, 1.0)).xyz;
        ivec3 c = clamp(ivec3(floor((q - uSelfCellsMin) / uSelfCellSize)), ivec3(0), uSelfCellCount - 1);
        selfBoundBytes = 4u;
        return dot(dir, n.xyz) > selfCells[(c.z * uSelfCellCount.y + c.y) * uSelfCellCount.x + c.x];
    }
    if (uSelfBoundMesh < 0 || int(texelFetch(uGBufferIds, px, 0).x) - 1 != uSelfBoundMesh) return false;
    if (uSelfBoundKind == 1 && n.w > 1.5) return false;
    return dot(dir, n.xyz) > uSelfBoundMargin;
}

struct PathResult {
    vec3 color;       // linear radiance, the first mirror's reflectance not applied (compose does)
    vec3 hit;         // final hit point; for STATUS_SKY the unit direction the path leaves in
    float status;     // STATUS_*
    uint fetches;     // probe texture fetches
    uint bvhBytes;    // bytes read from the BVH buffers: self test, reflector hits, exact fallback
    int probe;        // probe that answered the last segment, -1 for none
    int layer;        // the probe layer its hit lay on, -1 for none (sky, a reflector hit, unresolved)
    int bounces;      // extra mirror bounces after the G-buffer mirror
    bool fallback;    // some segment was resolved by the exact fallback
    uint why;         // PROBE_WHY_*: why the nearest probe left the unresolved segment unknown
};

const vec3 kFlagColor = vec3(1.0, 0.0, 1.0);

// Exact continuation through the whole scene (UNRESOLVED_POLICY 2), mirrors followed.
void exactContinuation(vec3 origin, vec3 dir, vec3 throughput, int mirrors, inout PathResult res) {
    for (;;) {
        BvhHit h = bvhClosestHitFrom(0, origin, dir, T_INF, res.bvhBytes);
        if (h.triangle < 0) {
            res.color = throughput * skyRadiance(dir);
            res.status = STATUS_SKY;
            res.hit = dir;  // where it leaves the scene (glare reads it)
            return;
        }
        BvhSurface s = bvhSurface(h, res.bvhBytes);
        vec3 sn = dot(s.normal, dir) > 0.0 ? -s.normal : s.normal;
        res.hit = s.position;
        res.status = STATUS_HIT;
        if (isMirrorMaterial(s.material)) {
            if (mirrors >= uBounces) {
                res.color = vec3(0.0);
                return;
            }
            ++mirrors;
            ++res.bounces;
            throughput *= materials[s.material].reflectance.rgb;
            origin = s.position + rayOffset(s.position) * sn;
            dir = normalize(reflect(dir, sn));
            continue;
        }
        res.color = throughput * surfaceShading(materialAlbedo(s.material, surfaceTexel(s.material, s.uv)), sn, s.position, s.material);
        return;
    }
}

// Which side of a surface a ray meets: from behind where it arrives on the side the mesh's own
// normal points away from (the probes' facing bit; for an exact hit BvhSurface::facing).
bool metFromBehind(vec3 meshNormal, vec3 dir) { return dot(meshNormal, dir) > 0.0; }

// The mesh's own normal at a probe's hit (the stored normal faces C; the facing bit says which
// way the mesh's points).
vec3 meshNormal(ProbeResult pr) { return pr.back ? -pr.normal : pr.normal; }

// Whether a probe's answer has the segment meet a surface from behind: its hit (the probe's
// texel) or, for PROBE_BEYOND, the reflector's exact hit. A ray through free space meets a
// closed solid's outside first, so from behind it meets only an open surface (a sheet, a shell
// seen through its opening, a mesh wound inside out), or a surface the probe's walk got to past
// a nearer one it missed: the far side of a part seen nearly edge-on from the probe, which no
// texel centre held (GLtron's light cycle: rays through the rear wheel's rim to its far side,
// or past it to the hull's inside). Such an answer stands only when a second probe, which sees
// the scene from elsewhere, gives the same one; else the segment is unresolved. A segment that
// leaves a mirror from behind (`leavesBehind`: a G-buffer normal turned around at a
// tessellated mirror's silhouette, or a bounce off a mirror met from behind) is inside a
// mirror: meeting a mirror from behind is then what it must do, and is not suspect. The
// reflector's hit is read once (mirrorRead) and kept for the bounce.
bool fromBehind(ProbeResult pr, vec3 dir, bool leavesBehind, BvhHit mirrorHit, inout BvhSurface mirrorSurface,
                inout bool mirrorRead, inout uint bytes) {
    if (pr.status == PROBE_HIT) return !(leavesBehind && pr.mirror) && metFromBehind(meshNormal(pr), dir);
    if (pr.status != PROBE_BEYOND || mirrorHit.triangle < 0 || leavesBehind) return false;
    if (!mirrorRead) {
        mirrorSurface = bvhSurface(mirrorHit, bytes);
        mirrorRead = true;
    }
    return metFromBehind(mirrorSurface.facing, dir);
}

// skipSelfTest: the first segment provably meets no mirror (selfTestSkippable); leavesBehind:
// it leaves the G-buffer's mirror from behind (a normal the G-buffer turned around).
PathResult tracePath(vec3 origin, vec3 dir, bool skipSelfTest, bool leavesBehind) {
    PathResult res;
    res.color = vec3(0.0);
    res.hit = vec3(0.0);
    res.status = STATUS_UNRESOLVED;
    res.fetches = 0u;
    res.bvhBytes = selfBoundBytes;
    res.probe = -1;
    res.layer = -1;
    res.bounces = 0;
    res.fallback = false;
    res.why = PROBE_WHY_NONE;
    vec3 throughput = vec3(1.0);
    int mirrors = 1;
    for (;;) {
        // The reflector, exactly.
        float tMirror = T_INF;
        BvhHit mirrorHit;
        mirrorHit.triangle = -1;
#ifdef SELF_EXACT
        if (!(skipSelfTest && mirrors == 1)) mirrorHit = bvhClosestHitFrom(uMirrorRoot, origin, dir, T_INF, res.bvhBytes);
        if (mirrorHit.triangle >= 0) tMirror = mirrorHit.t;
#endif
        // Probes nearest to the segment's origin first: pick the nearest untried one each time
        // (a handful of probes; a bit mask instead of a sorted local array).
        int count = min(uProbeCount, MAX_PROBES);
        ProbeResult pr;
        pr.status = PROBE_UNKNOWN;
        int answered = -1, nearest = -1;
        uint tried = 0u;
        int behindStatus = -1;  // the first answer from behind, and its t
        float behindT = 0.0;
        // The reflector's hit, read once (mirrorRead). Initialised although only read once set:
        // left undefined, llvmpipe's compiled shader gave other answers from one compile to the
        // next (a cold shader cache failed tests that a warm one passed).
        BvhSurface mirrorSurface = BvhSurface(vec3(0.0), vec3(0.0), vec3(0.0), vec2(0.0), 0u, 0u);
        bool mirrorRead = false;
        uint nearestWhy = PROBE_WHY_NONE;  // why the nearest probe did not answer
        float candidateT = 0.0;            // the first candidate hit's t (0: none yet)
        for (int k = 0; k < count; ++k) {
            int next = -1;
            float best = T_INF;
            for (int i = 0; i < count; ++i) {
                float di = distance(origin, probes[i].center.xyz);
                if ((tried & (1u << uint(i))) == 0u && di < best) {
                    best = di;
                    next = i;
                }
            }
            tried |= 1u << uint(next);
            if (k == 0) nearest = next;
            probeWhy = PROBE_WHY_NONE;
            pr = traceProbe(next, origin, dir, tMirror, res.fetches);
            if (k == 0) nearestWhy = probeWhy;
            // From behind: a second probe must give the same answer (see the header).
            if (fromBehind(pr, dir, leavesBehind, mirrorHit, mirrorSurface, mirrorRead, res.bvhBytes)) {
                if (pr.status == behindStatus && abs(pr.t - behindT) <= PROBE_HIT_PRECISION * pr.t) {
                    answered = next;
                    break;
                }
                if (behindStatus < 0) {
                    behindStatus = pr.status;
                    behindT = pr.t;
                }
                if (k == 0) nearestWhy = PROBE_WHY_FROM_BEHIND;
                pr.status = PROBE_UNKNOWN;
                continue;
            }
            if (pr.status != PROBE_UNKNOWN) {
                answered = next;
                break;
            }
#if UNRESOLVED_POLICY != 2 && !defined(PROBE_NO_AGREEMENT)
            // A hit no probe can confirm alone (a silhouette, a solid's entry, an edge against the
            // sky: ProbeResult's candidate) stands where a second probe, from elsewhere, puts one
            // at the same t. Only where no exact fallback follows: two views agreeing are right
            // more often than not (probes alone, hit accuracy up on every scene), but less often
            // than the fallback, which answers those rays exactly (with the rule before it, the
            // default hit accuracy fell on torus 0.99980 -> 0.99976 and dense 0.99958 -> 0.99940).
            // Only where the probe's texel footprint there is within PROBE_HIT_PRECISION of the
            // segment: coarser probes' candidates were as often wrong as right.
            if (pr.candidate) {
                float footprint = 2.0 / float(uProbeSize) * distance(origin + pr.t * dir, probes[next].center.xyz);
                bool behind = metFromBehind(meshNormal(pr), dir) && !(leavesBehind && pr.mirror);
                if (footprint <= PROBE_HIT_PRECISION * pr.t && !behind) {
                    if (candidateT > 0.0 && abs(pr.t - candidateT) <= PROBE_HIT_PRECISION * pr.t) {
                        pr.status = PROBE_HIT;
                        pr.nearest = true;  // its own texel's radiance: a silhouette's is not filtered across it
                        answered = next;
                        break;
                    }
                    if (candidateT <= 0.0) candidateT = pr.t;
                }
            }
#endif
        }
        res.probe = answered;
        res.layer = pr.status == PROBE_HIT ? pr.layer : -1;

        bool bounce = false;
        vec3 n;
        vec3 p;
        uint material;
        if (pr.status == PROBE_BEYOND) {
            // The reflector is nearer than anything the probes answered: it wins and bounces.
            BvhSurface s = mirrorRead ? mirrorSurface : bvhSurface(mirrorHit, res.bvhBytes);
            p = s.position;
            n = dot(s.normal, dir) > 0.0 ? -s.normal : s.normal;
            material = s.material;
            bounce = true;
            leavesBehind = metFromBehind(s.facing, dir);
            res.probe = -1;
        } else if (pr.status == PROBE_HIT) {
            p = origin + pr.t * dir;
            n = dot(pr.normal, dir) > 0.0 ? -pr.normal : pr.normal;
            bounce = pr.mirror;
            leavesBehind = metFromBehind(meshNormal(pr), dir);
            res.hit = p;
            res.status = STATUS_HIT;
            if (!bounce) {
                res.color = throughput * probeRadiance(answered, pr.layer, pr.nearest, p, pr.face, pr.texel, res.fetches);
                return res;
            }
            material = probeMaterial(answered, pr.layer, pr.face, pr.texel, res.fetches);
        } else if (pr.status == PROBE_SKY) {
            res.color = throughput * skyRadiance(dir);
            res.hit = dir;  // where it leaves the scene (glare reads it)
            res.status = STATUS_SKY;
            return res;
        } else {
            // No probe could decide.
            res.why = nearestWhy;
#if UNRESOLVED_POLICY == 2
            res.fallback = true;
            exactContinuation(origin, dir, throughput, mirrors, res);
#elif UNRESOLVED_POLICY == 1
            res.color = kFlagColor;
            res.status = STATUS_UNRESOLVED;
#else
            // Fill from the nearest probe as an environment map (sky where it stored none).
            int pe = max(nearest, 0);
            int f = faceOf(dir);
            ivec2 ij = texelOf(faceCoords(f, dir));
            TexelPlane s = fetchLayer(pe, 0, f, ij, res.fetches);
            res.color = throughput * (s.sky ? skyRadiance(dir) : probeRadiance(pe, 0, false, probes[pe].center.xyz + dir, f, ij, res.fetches));
            res.status = STATUS_UNRESOLVED;
#endif
            return res;
        }
        // A mirror: reflect, or end dark when the budget is spent (the reference's rule).
        res.hit = p;
        res.status = STATUS_HIT;
        if (mirrors >= uBounces) {
            res.color = vec3(0.0);
            return res;
        }
        ++mirrors;
        ++res.bounces;
        throughput *= materials[material].reflectance.rgb;
        origin = p + rayOffset(p) * n;
        dir = normalize(reflect(dir, n));
    }
    return res;
}

// ReflectionTarget::info of a traced path (src/passes/reflection_target.h): fetches, the packed outcome,
// and the bytes it read: kProbeTexelBytes per probe fetch, what a hierarchy cell has more
// (kProbeHierarchyTexelBytes) per hierarchy fetch, and the BVH's bytes.
uvec4 pathInfo(PathResult r) {
    return uvec4(r.fetches,
                 packRayInfo(r.status, r.probe, r.bounces, r.layer) | (r.fallback ? RAY_INFO_FALLBACK : 0u) | (r.why << RAY_INFO_WHY_SHIFT),
                 uint(PROBE_TEXEL_BYTES) * r.fetches + uint(PROBE_HIERARCHY_TEXEL_BYTES - PROBE_TEXEL_BYTES) * probeHierarchyFetches +
                     r.bvhBytes,
                 0u);
}
