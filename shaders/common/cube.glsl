// Cube map face conventions (OpenGL's, section 8.13 of the 4.5 spec). Face f looks along
// major axis +X, -X, +Y, -Y, +Z, -Z; viewFromWorldFace(f) renders that face so that sampling
// the cube map with a direction returns what lies in that direction.

// Rotation part of a look-at from the probe centre along face f, with GL's cube map up vectors.
mat3 faceBasis(int face) {
    // Rows: right, up, -forward (camera space: x right, y up, looking down -z).
    const vec3 forward[6] = vec3[6](vec3(1, 0, 0), vec3(-1, 0, 0), vec3(0, 1, 0), vec3(0, -1, 0), vec3(0, 0, 1), vec3(0, 0, -1));
    const vec3 up[6] = vec3[6](vec3(0, -1, 0), vec3(0, -1, 0), vec3(0, 0, 1), vec3(0, 0, -1), vec3(0, -1, 0), vec3(0, -1, 0));
    vec3 f = forward[face];
    vec3 r = cross(f, up[face]);
    vec3 u = cross(r, f);
    return transpose(mat3(r, u, -f));  // columns of the transpose are the rows r, u, -f
}
