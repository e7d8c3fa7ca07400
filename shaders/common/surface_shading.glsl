// What a surface looks like wherever cubetrace shades one: the probes' stored radiance, the
// exact fallback and the `exact` method, `planar`, and the compose pass of cubetrace's own
// frames. A host replaces this file's text with its own function of the same signature
// (RenderOptions::surfaceShading, docs/embedding.md) so that reflections take its look. It must
// depend on the surface point only, never on the viewer: a probe stores one radiance per
// texel for every ray that will meet it. It may use what common/shading.glsl declares
// (lighting, materials, shadeSurface, skyRadiance).
//   albedo    the material's base colour times its texture at the point (linear RGB)
//   n         unit normal, facing the side the surface is seen from
//   position  world-space point
//   material  index into the scene's materials
vec3 surfaceShading(vec3 albedo, vec3 n, vec3 position, uint material) { return shadeSurface(albedo, n); }
