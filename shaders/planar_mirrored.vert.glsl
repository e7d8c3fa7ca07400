#version 450 core
// Method `planar`, pass 1: the scene reflected about the mirror's plane, seen by the real
// camera. Positions stay real for the fragment shader; only gl_Position is reflected.
layout(location = 0) in vec3 inPosition;  // world space (meshes are uploaded pre-transformed)
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec2 inUv;

uniform mat4 uClipFromWorld;  // the camera's clipFromWorld times the reflection about the plane
uniform vec4 uPlane;          // dot(xyz, p) + w > 0 on the camera's side of the mirror

out vec3 vPosition;
out vec3 vNormal;
out vec2 vUv;

void main() {
    vPosition = inPosition;
    vNormal = inNormal;
    vUv = inUv;
    gl_Position = uClipFromWorld * vec4(inPosition, 1.0);
    // What lies behind the mirror cannot be seen in it; its reflection would land in front.
    gl_ClipDistance[0] = dot(uPlane.xyz, inPosition) + uPlane.w;
}
