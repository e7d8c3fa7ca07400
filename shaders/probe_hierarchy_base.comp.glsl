#version 450 core
// Min/max distance hierarchy, level 0: per texel, the range of distances from C that the
// finest test's surface reconstruction (the texel's plane) takes anywhere inside the texel's
// pyramid. Conservative by construction: the minimum is exact (the plane's nearest point may
// lie inside the texel, not at a corner), the maximum is +inf where the plane turns edge-on.
// Texels without a surface on the layer hold (+inf, +inf): they never stop a ray in front of
// the layer. The max is negated where the interval in front of the layer is solid (the layer
// a back face right behind a front face): the walk may not skip through such a cell. Layout:
// one 2D array texture, slice 6 (k P + p) + f as the probes' (src/passes/probes.h), mip level
// l = cells of 2^l x 2^l texels (src/passes/probe_hierarchy.cpp).
#include "common/probe_trace.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, rg32f) uniform writeonly image2DArray uLevel0;
uniform int uFirstLayer = 0;  // the dispatch covers layers uFirstLayer.. (a partial rebuild)

void main() {
    ivec3 id = ivec3(gl_GlobalInvocationID) + ivec3(0, 0, uFirstLayer);
    if (any(greaterThanEqual(id.xy, ivec2(uProbeSize)))) return;
    int f = id.z % 6, layer = id.z / 6 / uProbeCount, probe = id.z / 6 % uProbeCount;
    uint fetches = 0u;
    TexelPlane s = fetchLayer(probe, layer, f, id.xy, fetches);
    if (s.sky) {
        imageStore(uLevel0, id, vec4(T_INF, T_INF, 0.0, 0.0));
        return;
    }
    // Along a direction w the plane lies at depth h / cos(angle(w, m)), h = its distance from
    // C and m = -n the direction of its nearest point. Every direction in the texel is within
    // the texel's angular radius rho of its centre direction c, so its angle to m is at least
    // angle(c, m) - rho: h / cos(max(0, angle(c, m) - rho)) bounds the depth from below over
    // the whole texel (the nearest point may lie inside the texel, not at a corner). The
    // largest depth is at a corner (the farthest direction from m of a convex cell), +inf
    // where a corner sees the plane edge-on.
    vec3 M = kFaceM[f], S = kFaceS[f], T = kFaceT[f];
    vec2 lo = vec2(id.xy) / float(uProbeSize) * 2.0 - 1.0, hi = vec2(id.xy + 1) / float(uProbeSize) * 2.0 - 1.0;
    vec3 c = normalize(texelDirection(f, id.xy));
    vec3 m = -s.normal;
    float h = dot(s.point, m);  // > 0: the bake faces normals toward C
    float cosCorner = 1.0, mx = 0.0;
    for (int k = 0; k < 4; ++k) {
        vec2 uv = vec2((k & 1) != 0 ? hi.x : lo.x, (k & 2) != 0 ? hi.y : lo.y);
        vec3 w = normalize(M + uv.x * S + uv.y * T);
        cosCorner = min(cosCorner, dot(w, c));
        float cw = dot(w, m);
        mx = max(mx, cw > 0.0 ? h / cw : T_INF);
    }
    float angle = max(0.0, acos(clamp(dot(c, m), -1.0, 1.0)) - acos(clamp(cosCorner, -1.0, 1.0)));
    float mn = angle < 1.5707963 ? h / cos(angle) : T_INF;
    // Round outward by a few ulps: the walk compares against these in float.
    mn = min(mn, s.point == vec3(0.0) ? 0.0 : length(s.point)) * (1.0 - 1e-5);
    mx = mx >= T_INF ? T_INF : mx * (1.0 + 1e-5);
    bool solid = false;
    if (layer > 0 && s.back) {
        TexelPlane nearer = fetchLayer(probe, layer - 1, f, id.xy, fetches);
        solid = !nearer.sky && !nearer.back;
    }
    imageStore(uLevel0, id, vec4(mn, solid ? -mx : mx, 0.0, 0.0));
}
