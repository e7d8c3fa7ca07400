#version 450 core
// Method `planar`, pass 1: radiance and real position of the surface each reflected camera
// ray meets first (the depth test runs in the reflected space, i.e. along the reflected rays).
#include "common/shading.glsl"

in vec3 vPosition;
in vec3 vNormal;
in vec2 vUv;

uniform uint uMaterial;
uniform vec3 uMirroredEye;  // the camera reflected about the plane: where reflected rays come from
layout(binding = BINDING_TEX_BASE_COLOR) uniform sampler2D uBaseColor;

layout(location = 0) out vec4 outRadiance;
layout(location = 1) out vec4 outPosition;  // xyz real world position, w = 1 where covered

void main() {
    // Face the normal toward the reflected ray's origin, as the reference does; the mirrored
    // eye lies on the same side of the surface as every mirror point on that ray.
    vec3 n = normalize(vNormal);
    if (dot(n, uMirroredEye - vPosition) < 0.0) n = -n;
    // Level 0, bilinear: what the probes and the CPU reference sample.
    vec3 albedo = materialAlbedo(uMaterial, textureLod(uBaseColor, vUv, 0.0));
    outRadiance = vec4(surfaceShading(albedo, n, vPosition, uMaterial), 1.0);
    outPosition = vec4(vPosition, 1.0);
}
