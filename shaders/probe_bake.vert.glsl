#version 450 core
#extension GL_ARB_shader_viewport_layer_array : require
// The faces of one probe a mesh can appear in, in one instanced draw: instance i renders the
// i-th face set in uFaceMask (the faces the mesh's bounds reach, src/passes/probes.cpp) by
// writing gl_Layer from the vertex shader (no geometry shader). The framebuffer holds one depth
// layer of every probe, so the layer index is 6 p + f.
#include "common/cube.glsl"

layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec2 inUv;

uniform vec3 uProbeCenter;
uniform int uProbeIndex;
uniform float uNear;
uniform float uFar;
uniform uint uFaceMask = 63u;

out vec3 vPosition;
out vec3 vNormal;
out vec2 vUv;
flat out int vSlice;

void main() {
    int face = 0;
    for (int seen = -1; face < 6; ++face)
        if ((uFaceMask & (1u << uint(face))) != 0u && ++seen == gl_InstanceID) break;
    vec3 v = faceBasis(face) * (inPosition - uProbeCenter);
    // 90 degree symmetric perspective: x_clip = x, y_clip = y, w_clip = -z.
    float a = -(uFar + uNear) / (uFar - uNear);
    float b = -2.0 * uFar * uNear / (uFar - uNear);
    gl_Position = vec4(v.x, v.y, a * v.z + b, -v.z);
    gl_Layer = uProbeIndex * 6 + face;
    vSlice = gl_Layer;
    vPosition = inPosition;
    vNormal = inNormal;
    vUv = inUv;
}
