#version 450 core
#include "common/shading.glsl"

in vec3 vPosition;
in vec3 vNormal;
in vec2 vUv;

uniform uint uMaterial;
uniform uint uMesh;
layout(binding = BINDING_TEX_BASE_COLOR) uniform sampler2D uBaseColor;

layout(location = 0) out vec4 outPosition;  // xyz world position, w = 1 where covered
layout(location = 1) out vec4 outNormal;    // xyz unit normal facing the camera, w: 0 not a mirror,
                                             // 1 a mirror, 2 a mirror whose normal was turned around
layout(location = 2) out vec4 outAlbedo;    // linear albedo
layout(location = 3) out uvec2 outIds;      // x = mesh index + 1 (0 = background), y = material index

void main() {
    // Face the normal toward the viewer so that back faces (inside of a room, single-sided
    // panels) reflect like front faces.
    vec3 n = normalize(vNormal);
    bool turned = dot(n, camera.eye.xyz - vPosition) < 0.0;
    if (turned) n = -n;
    outPosition = vec4(vPosition, 1.0);
    // Mirrors say whether their normal was turned: the self-test bound (reflection_path.glsl)
    // needs the mesh's own side.
    outNormal = vec4(n, isMirrorMaterial(uMaterial) ? (turned ? 2.0 : 1.0) : 0.0);
    outAlbedo = vec4(materialAlbedo(uMaterial, texture(uBaseColor, vUv)), 1.0);
    outIds = uvec2(uMesh + 1u, uMaterial);
}
