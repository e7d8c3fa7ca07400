#version 450 core
// Min/max distance hierarchy, level 0: per texel, the range of distances from C that the
// finest test's surface reconstruction (the texel's plane) takes anywhere inside the texel's
// pyramid. Conservative by construction: the minimum is exact (the plane's nearest point may
// lie inside the texel, not at a corner), the maximum is +inf where the plane turns edge-on.
// Sky texels hold (+inf, +inf): they never stop a ray. Layout: one 2D array texture, layer
// 6 p + f, mip level l = cells of 2^l x 2^l texels (src/passes/probe_hierarchy.cpp).
#include "common/probe_trace.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, rg32f) uniform writeonly image2DArray uLevel0;

float depthAlong(TexelPlane s, vec3 w) {
    float den = dot(w, s.normal), num = dot(s.point, s.normal);
    return den < 0.0 ? num / den : T_INF;
}

// Smallest plane depth over the great-circle arc from a to b (unit directions): at the arc's
// direction closest to -n when that lies between them, else at an end.
float arcMin(TexelPlane s, vec3 a, vec3 b) {
    float m = min(depthAlong(s, a), depthAlong(s, b));
    vec3 e = cross(a, b);  // normal of the arc's plane through C
    float el = length(e);
    if (el == 0.0) return m;
    e /= el;
    vec3 q = -s.normal - dot(-s.normal, e) * e;  // -n projected into the arc's plane
    float ql = length(q);
    if (ql == 0.0) return m;
    q /= ql;
    // q lies on the arc when it is on the inner side of both end points.
    if (dot(cross(a, q), e) >= 0.0 && dot(cross(q, b), e) >= 0.0) m = min(m, depthAlong(s, q));
    return m;
}

void main() {
    ivec3 id = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(id.xy, ivec2(uProbeSize)))) return;
    int probe = id.z / 6, f = id.z % 6;
    uint fetches = 0u;
    TexelPlane s = fetchTexel(probe, f, id.xy, fetches);
    if (s.sky) {
        imageStore(uLevel0, id, vec4(T_INF, T_INF, 0.0, 0.0));
        return;
    }
    // The texel's pyramid: its four corner directions.
    vec2 lo = vec2(id.xy) / float(uProbeSize) * 2.0 - 1.0, hi = vec2(id.xy + 1) / float(uProbeSize) * 2.0 - 1.0;
    vec3 M = kFaceM[f], S = kFaceS[f], T = kFaceT[f];
    vec3 c[4] = vec3[4](normalize(M + lo.x * S + lo.y * T), normalize(M + hi.x * S + lo.y * T),
                        normalize(M + hi.x * S + hi.y * T), normalize(M + lo.x * S + hi.y * T));
    float mn = T_INF, mx = 0.0;
    for (int k = 0; k < 4; ++k) {
        mn = min(mn, arcMin(s, c[k], c[(k + 1) % 4]));
        mx = max(mx, depthAlong(s, c[k]));
    }
    // The plane's foot point (the nearest point to C) inside the pyramid: the perpendicular
    // distance is the minimum. Inside when -n is on the inner side of all four edges.
    // Inside when -n lies on the same side of all four edge planes (whatever the corners'
    // winding) and in front of C.
    vec3 foot = -s.normal;
    int positive = 0, negative = 0;
    for (int k = 0; k < 4; ++k) {
        float side = dot(cross(c[k], c[(k + 1) % 4]), foot);
        positive += side >= 0.0 ? 1 : 0;
        negative += side <= 0.0 ? 1 : 0;
    }
    bool inside = dot(foot, M) > 0.0 && (positive == 4 || negative == 4);
    if (inside) mn = min(mn, -dot(s.point, s.normal));
    // Round outward by a few ulps: the walk compares against these in float.
    imageStore(uLevel0, id, vec4(mn * (1.0 - 1e-6), mx >= T_INF ? T_INF : mx * (1.0 + 1e-6), 0.0, 0.0));
}
