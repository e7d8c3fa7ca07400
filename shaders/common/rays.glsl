// Reflection rays from the G-buffer: the GLSL side of src/reference/rays.h (same rule, so the
// CPU reference and every GPU method trace the same rays).

// Origin offset along the normal: 1e-4 of the point's magnitude, at least 1e-4 world units.
float rayOffset(vec3 p) {
    vec3 a = abs(p);
    return 1e-4 * max(1.0, max(a.x, max(a.y, a.z)));
}

// The reflected ray leaving G-buffer point p with camera-facing unit normal n.
void reflectionRay(vec3 p, vec3 n, vec3 eye, out vec3 origin, out vec3 dir) {
    origin = p + rayOffset(p) * n;
    dir = normalize(reflect(normalize(p - eye), n));
}

// Per-pixel status codes in ReflectionTarget::hit.w (src/passes/reflection_target.h).
#define STATUS_NONE 0.0
#define STATUS_HIT 1.0
#define STATUS_SKY 2.0
#define STATUS_UNRESOLVED 3.0

// ReflectionTarget::info.y (src/passes/reflection_target.h, unpackRayInfo): status in bits 0-3, the
// answering probe + 1 in bits 4-11 (0: none), extra mirror bounces in bits 12-15, bit 16 set
// when the exact fallback resolved part of the path, the probe layer of the last segment's
// hit + 1 in bits 17-20 (0: none), why the probes left a segment unknown in bits 21-24
// (PROBE_WHY_*, common/probe_trace.glsl: the nearest probe's reason, for the segment that went
// unresolved or to the fallback; 0: none).
#define RAY_INFO_FALLBACK 0x10000u
#define RAY_INFO_WHY_SHIFT 21u
uint packRayInfo(float status, int probe, int bounces, int layer) {
    return uint(status) | (uint(clamp(probe + 1, 0, 255)) << 4) | (uint(clamp(bounces, 0, 15)) << 12) |
           (uint(clamp(layer + 1, 0, 15)) << 17);
}
