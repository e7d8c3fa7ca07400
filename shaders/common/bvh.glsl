// Closest-hit ray traversal of the flat BVH of src/methods/bvh.h (built by Embree's BVH
// builder, flattened depth-first).
//
// Storage buffers (std430; the C++ side is GpuBvh in src/methods/bvh.h, binding::kSsboBvh*):
//   binding 1  BvhNodes       32 bytes per node: boundsMin, first, boundsMax, count
//                             count > 0: leaf over triangles [first, first + count)
//                             count == 0: inner node, children at (index + 1) and first
//                             no nodes at all: an empty scene, every ray misses
//   binding 2  BvhTriangles   48 bytes, leaf order: world vertices + mesh, primitive, material
//   binding 3  BvhAttributes  64 bytes, same order: vertex normals (xyz) with u (w), and v's
// Binding 0 is the materials buffer of scene.glsl.
//
// The includer defines BVH_STACK_SIZE (kBvhMaxDepth): an ordered walk keeps at most one
// pending sibling per level, so the BVH depth bounds the stack.
#ifndef BVH_STACK_SIZE
#define BVH_STACK_SIZE 64
#endif

// Bytes read, counted per ray into the caller's `bytes` (bytes per ray, docs/accuracy.md): the
// record sizes above, passed in by bvhDefines() (src/methods/bvh.h) from the C++ structs the
// buffers are uploaded from. Every read of a record counts the whole record: each vec3 shares
// its 16-byte std430 slot with the int or uint after it, so the 16-byte loads that fetch a
// node's bounds (or its first and count, one in each slot) or a triangle's vertices bring the
// whole node or triangle. No cache is modelled: a record read twice (a child's box by its
// parent, then its first and count when it is entered; a hit triangle tested, then shaded)
// counts twice.
#if !defined(BVH_NODE_BYTES) || !defined(BVH_TRIANGLE_BYTES) || !defined(BVH_ATTRIBUTE_BYTES)
#error "bvh.glsl needs BVH_NODE_BYTES, BVH_TRIANGLE_BYTES and BVH_ATTRIBUTE_BYTES (bvhDefines())"
#endif

#define BINDING_SSBO_BVH_NODES 1
#define BINDING_SSBO_BVH_TRIANGLES 2
#define BINDING_SSBO_BVH_ATTRIBUTES 3

struct BvhNode {
    vec3 boundsMin;
    int first;
    vec3 boundsMax;
    int count;
};

struct BvhTriangle {
    vec3 v0;
    uint mesh;  // index into Scene::meshes
    vec3 v1;
    uint prim;  // triangle index within the mesh
    vec3 v2;
    uint material;
};

struct BvhAttributes {
    vec4 normalU[3];  // per vertex: world-space unit normal, w = texture u
    vec4 v;           // texture v of the three vertices (v = 0 is the image's top row)
};

layout(std430, binding = BINDING_SSBO_BVH_NODES) readonly buffer BvhNodes {
    BvhNode bvhNodes[];
};
layout(std430, binding = BINDING_SSBO_BVH_TRIANGLES) readonly buffer BvhTriangles {
    BvhTriangle bvhTriangles[];
};
layout(std430, binding = BINDING_SSBO_BVH_ATTRIBUTES) readonly buffer BvhAttributeBuffer {
    BvhAttributes bvhAttributes[];
};

// Closest hit: triangle < 0 when the ray met nothing before tMax. barycentric holds the
// weights of v0, v1, v2 (they sum to 1).
struct BvhHit {
    float t;
    int triangle;
    vec3 barycentric;
};

// A ray prepared once for all its box and triangle tests.
struct BvhRay {
    vec3 origin;
    vec3 invDir;  // 1 / dir with zero components replaced by a tiny same-signed value
    ivec3 k;      // watertight test: axis permutation, k.z = the largest |dir| component
    vec3 shear;   // Sx, Sy, Sz of Woop et al.
};

BvhRay bvhMakeRay(vec3 origin, vec3 dir) {
    BvhRay r;
    r.origin = origin;
    // 1/0 = inf would make (bound - origin) * invDir = 0 * inf = NaN for a ray in a box's
    // plane; 1e-30 keeps the products finite for every coordinate a scene can hold.
    vec3 safe = mix(dir, mix(vec3(1e-30), vec3(-1e-30), lessThan(dir, vec3(0.0))), lessThan(abs(dir), vec3(1e-30)));
    r.invDir = 1.0 / safe;
    // Watertight ray-triangle intersection, Woop, Benthin & Wald, JCGT 2(1), 2013: shear the
    // triangle into the ray's space, then 2D edge functions that two triangles sharing an edge
    // evaluate identically, so no ray slips through a closed mesh.
    vec3 a = abs(dir);
    int kz = a.x > a.y ? (a.x > a.z ? 0 : 2) : (a.y > a.z ? 1 : 2);
    int kx = (kz + 1) % 3, ky = (kx + 1) % 3;
    if (dir[kz] < 0.0) {  // keep the winding, so U, V, W have one sign for front faces
        int s = kx;
        kx = ky;
        ky = s;
    }
    r.k = ivec3(kx, ky, kz);
    r.shear = vec3(dir[kx] / dir[kz], dir[ky] / dir[kz], 1.0 / dir[kz]);
    return r;
}

// Slab test against [lo, hi] for t in [0, tMax]; tEntry = where the ray enters.
bool bvhBoxTest(BvhRay r, vec3 lo, vec3 hi, float tMax, out float tEntry) {
    vec3 t0 = (lo - r.origin) * r.invDir, t1 = (hi - r.origin) * r.invDir;
    vec3 tn = min(t0, t1), tf = max(t0, t1);
    tEntry = max(max(tn.x, tn.y), max(tn.z, 0.0));
    // Widen the exit by 2 gamma(3) (Ize, "Robust BVH ray traversal", JCGT 2013): the rounded
    // slab distances must not cull a box the ray touches, e.g. a flat box around a wall.
    float tExit = min(min(tf.x, tf.y), tf.z) * 1.0000004;
    return tEntry <= min(tExit, tMax);
}

// The includer may define BVH_SKIP_TRIANGLE(tri) (a BvhTriangle): triangles it holds true for
// are not there for the traversal (the probes' silhouette pass skips the meshes the bake left
// out); and BVH_ANY_HIT (a bool expression): where true, the traversal returns the first hit
// it finds, not the closest.
// Watertight test of triangle `index`; on a hit closer than hit.t, updates hit.
void bvhTriangleTest(BvhRay r, int index, inout BvhHit hit) {
    BvhTriangle tri = bvhTriangles[index];
#ifdef BVH_SKIP_TRIANGLE
    if (BVH_SKIP_TRIANGLE(tri)) return;
#endif
    vec3 a = tri.v0 - r.origin, b = tri.v1 - r.origin, c = tri.v2 - r.origin;
    int kx = r.k.x, ky = r.k.y, kz = r.k.z;
    float ax = a[kx] - r.shear.x * a[kz], ay = a[ky] - r.shear.y * a[kz];
    float bx = b[kx] - r.shear.x * b[kz], by = b[ky] - r.shear.y * b[kz];
    float cx = c[kx] - r.shear.x * c[kz], cy = c[ky] - r.shear.y * c[kz];
    // precise: each edge function as two products and a difference, never fused into an FMA.
    // A neighbour evaluates the shared edge with its operands swapped (bx * cy - by * cx), and
    // only unfused is that exactly -u, the cancellation watertightness rests on (NVIDIA's
    // compiler fuses a * b - c * d where it may).
    precise float u = cx * by - cy * bx;  // weight of v0
    precise float v = ax * cy - ay * cx;  // weight of v1
    precise float w = bx * ay - by * ax;  // weight of v2
    // Edge values of exactly 0 count as inside for both triangles of a shared edge: a ray
    // through the edge hits one of them (Woop et al. refine such zeros in double precision
    // only to pick one; either is a correct hit).
    if ((u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0)) return;
    float det = u + v + w;
    if (det == 0.0) return;  // the ray lies in the triangle's plane
    float tScaled = r.shear.z * (u * a[kz] + v * b[kz] + w * c[kz]);
    float t = tScaled / det;
    if (!(t > 0.0 && t < hit.t)) return;
    hit.t = t;
    hit.triangle = index;
    hit.barycentric = vec3(u, v, w) / det;
}

// Closest hit along origin + t * dir (dir unit length) for t in (0, tMax) in the BVH whose
// root node is `root` (GpuBvh::root; several BVHs may share the buffers), no hit for root < 0.
// No bias beyond the origin offset the caller applied (rays.glsl). Adds the bytes it reads to
// `bytes`: a node per box test and per node entered, a triangle per triangle test.
BvhHit bvhClosestHitFrom(int root, vec3 origin, vec3 dir, float tMax, inout uint bytes) {
    BvhHit hit;
    hit.t = tMax;
    hit.triangle = -1;
    hit.barycentric = vec3(0.0);
    if (root < 0 || root >= bvhNodes.length()) return hit;
    BvhRay r = bvhMakeRay(origin, dir);
    float tEntry;
    bytes += uint(BVH_NODE_BYTES);
    if (!bvhBoxTest(r, bvhNodes[root].boundsMin, bvhNodes[root].boundsMax, tMax, tEntry)) return hit;

    int stackNode[BVH_STACK_SIZE];
    float stackEntry[BVH_STACK_SIZE];
    int sp = 0;
    int node = root;
    for (;;) {
        BvhNode n = bvhNodes[node];
        bytes += uint(BVH_NODE_BYTES);
        if (n.count > 0) {
            bytes += uint(n.count) * uint(BVH_TRIANGLE_BYTES);
            for (int i = n.first; i < n.first + n.count; ++i) bvhTriangleTest(r, i, hit);
#ifdef BVH_ANY_HIT
            if (BVH_ANY_HIT && hit.triangle >= 0) return hit;  // any hit will do: the first found ends the walk
#endif
        } else {
            // Test both children here and walk the nearer first, so the farther one is often
            // culled by the hit found meanwhile.
            int near = node + 1, far = n.first;
            float tNear, tFar;
            bytes += 2u * uint(BVH_NODE_BYTES);
            bool hitNear = bvhBoxTest(r, bvhNodes[near].boundsMin, bvhNodes[near].boundsMax, hit.t, tNear);
            bool hitFar = bvhBoxTest(r, bvhNodes[far].boundsMin, bvhNodes[far].boundsMax, hit.t, tFar);
            if (hitNear && hitFar) {
                if (tFar < tNear) {
                    int s = near;
                    near = far;
                    far = s;
                    float st = tNear;
                    tNear = tFar;
                    tFar = st;
                }
                stackNode[sp] = far;
                stackEntry[sp] = tFar;
                ++sp;
                node = near;
                continue;
            }
            if (hitNear || hitFar) {
                node = hitNear ? near : far;
                continue;
            }
        }
        // Next pending node that can still hold a closer hit.
        bool more = false;
        while (sp > 0 && !more) {
            --sp;
            more = stackEntry[sp] <= hit.t;
            node = stackNode[sp];
        }
        if (!more) break;
    }
    return hit;
}

// Closest hit in the first (or only) BVH of the buffers.
BvhHit bvhClosestHit(vec3 origin, vec3 dir, float tMax, inout uint bytes) { return bvhClosestHitFrom(0, origin, dir, tMax, bytes); }

// Shading inputs at a hit, as the CPU reference computes them (src/reference/embree_tracer.cpp).
struct BvhSurface {
    vec3 position;  // barycentric blend of the corners: on the triangle to rounding, unlike
                    // origin + t * dir whose error grows with t (a better next-bounce origin)
    vec3 normal;    // interpolated unit shading normal, not yet faced toward the ray
    vec3 facing;    // the triangle's own plane normal (not unit), on the shading normal's side:
                    // which side of the surface is the mesh's outside (the probes' facing bit)
    vec2 uv;
    uint material;
    uint mesh;
};

// Reads the hit's triangle again and its attributes; adds both to `bytes`.
BvhSurface bvhSurface(BvhHit hit, inout uint bytes) {
    BvhTriangle tri = bvhTriangles[hit.triangle];
    BvhAttributes a = bvhAttributes[hit.triangle];
    bytes += uint(BVH_TRIANGLE_BYTES + BVH_ATTRIBUTE_BYTES);
    vec3 b = hit.barycentric;
    BvhSurface s;
    s.position = b.x * tri.v0 + b.y * tri.v1 + b.z * tri.v2;
    vec3 n = b.x * a.normalU[0].xyz + b.y * a.normalU[1].xyz + b.z * a.normalU[2].xyz;
    // Opposite vertex normals can cancel; the geometric normal is then the only sensible one.
    if (dot(n, n) < 1e-12) n = cross(tri.v1 - tri.v0, tri.v2 - tri.v0);
    s.normal = normalize(n);
    vec3 g = cross(tri.v1 - tri.v0, tri.v2 - tri.v0);
    s.facing = dot(g, s.normal) < 0.0 ? -g : g;
    s.uv = vec2(b.x * a.normalU[0].w + b.y * a.normalU[1].w + b.z * a.normalU[2].w, dot(b, a.v.xyz));
    s.material = tri.material;
    s.mesh = tri.mesh;
    return s;
}
