#include "methods/planar.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <cubetrace/error.h>

namespace cubetrace {

std::optional<MirrorPlane> fitMirrorPlane(const Scene& scene) {
    std::optional<std::size_t> mirror;
    for (std::size_t i = 0; i < scene.meshes.size(); ++i) {
        if (!scene.isMirror(scene.meshes[i])) continue;
        CT_CHECK_AS(ErrorKind::Usage, !mirror)
            << "planar needs a planar mirror, and only one: scene '" << scene.name << "' has mirrors '"
            << scene.meshes[*mirror].name << "' and '" << scene.meshes[i].name << "'; use another method";
        mirror = i;
    }
    if (!mirror) return std::nullopt;
    const Mesh& mesh = scene.meshes[*mirror];
    const std::vector<glm::vec3> world = worldPositions(mesh);

    // Normal: the sum of the triangles' area vectors, each turned to agree with the largest
    // one, so a flat mesh with mixed winding does not cancel itself out. Point on the plane:
    // the area-weighted centroid. Double precision: the deviation test below looks at 1e-4.
    const auto corner = [&](std::size_t t, int k) { return glm::dvec3(world[mesh.indices[3 * t + std::size_t(k)]]); };
    glm::dvec3 largest(0.0);
    for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
        const glm::dvec3 a = glm::cross(corner(t, 1) - corner(t, 0), corner(t, 2) - corner(t, 0));
        if (glm::dot(a, a) > glm::dot(largest, largest)) largest = a;
    }
    CT_CHECK_AS(ErrorKind::Usage, glm::dot(largest, largest) > 0.0)
        << "planar needs a planar mirror: mirror '" << mesh.name << "' of scene '" << scene.name << "' has no area";
    glm::dvec3 sum(0.0), centroid(0.0);
    double area = 0.0;
    for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
        const glm::dvec3 a = glm::cross(corner(t, 1) - corner(t, 0), corner(t, 2) - corner(t, 0));
        sum += glm::dot(a, largest) < 0.0 ? -a : a;
        const double w = glm::length(a);
        centroid += w * (corner(t, 0) + corner(t, 1) + corner(t, 2)) / 3.0;
        area += w;
    }
    MirrorPlane plane;
    plane.mesh = *mirror;
    plane.normal = glm::normalize(sum);
    plane.offset = -glm::dot(plane.normal, centroid / area);
    const Bounds b = scene.worldBounds(mesh);
    const double tolerance = kPlanarTolerance * glm::length(glm::dvec3(b.extent()));
    for (const glm::vec3& p : world)
        plane.maxDeviation = std::max(plane.maxDeviation, std::abs(glm::dot(plane.normal, glm::dvec3(p)) + plane.offset));
    CT_CHECK_AS(ErrorKind::Usage, plane.maxDeviation <= tolerance)
        << "planar needs a planar mirror: mirror '" << mesh.name << "' of scene '" << scene.name << "' lies up to "
        << plane.maxDeviation << " m off its best plane (tolerance " << tolerance
        << " m); use a method for curved mirrors (e.g. exact)";
    return plane;
}

PlanarMethod::PlanarMethod(const gl::ShaderSources& shaders, const Scene& scene)
    : mirroredProgram_(gl::buildProgram(
          shaders, {.label = "planar mirrored view", .stages = {"planar_mirrored.vert.glsl", "planar_mirrored.frag.glsl"}})),
      resolveProgram_(
          gl::buildProgram(shaders, {.label = "planar resolve", .stages = {"fullscreen.vert.glsl", "planar.frag.glsl"}})),
      emptyVao_("planar fullscreen"),
      scene_(scene),
      plane_(fitMirrorPlane(scene)) {}

void PlanarMethod::makeView(int width, int height) {
    view_.width = width;
    view_.height = height;
    view_.radiance = gl::Texture("planar:radiance", {.format = GL_RGBA16F, .width = width, .height = height});
    view_.position = gl::Texture("planar:position", {.format = GL_RGBA32F, .width = width, .height = height});
    view_.depth = gl::Texture("planar:depth", {.format = GL_DEPTH_COMPONENT32F, .width = width, .height = height});
    view_.framebuffer = gl::Framebuffer("planar mirrored view");
    const GLuint fb = view_.framebuffer.id();
    glNamedFramebufferTexture(fb, GL_COLOR_ATTACHMENT0, view_.radiance.id(), 0);
    glNamedFramebufferTexture(fb, GL_COLOR_ATTACHMENT1, view_.position.id(), 0);
    glNamedFramebufferTexture(fb, GL_DEPTH_ATTACHMENT, view_.depth.id(), 0);
    const GLenum buffers[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glNamedFramebufferDrawBuffers(fb, 2, buffers);
    CT_CHECK(glCheckNamedFramebufferStatus(fb, GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE) << "planar view incomplete";
}

void PlanarMethod::trace(const FrameInputs& in, ReflectionTarget& target) {
    CT_CHECK(&in.scene.scene() == &scene_) << "planar: traced with another scene than it was made for";
    if (!plane_) return;  // no mirror, no mirror pixels
    if (view_.width != target.width || view_.height != target.height) makeView(target.width, target.height);
    // This frame's camera as uploaded: the scene's, or a host's (traceHostFrame), whose G-buffer
    // pixels pass 1 must meet exactly.
    const CameraUniforms& camera = in.scene.cameraUniforms();
    const glm::dvec3 eye(camera.eye);

    // The plane's normal turned toward the camera, so clip distances are positive on its side.
    glm::dvec3 n = plane_->normal;
    double offset = plane_->offset;
    if (glm::dot(n, eye) + offset < 0.0) {
        n = -n;
        offset = -offset;
    }
    // worldFromMirrored: x -> x - 2 (n.x + offset) n, a reflection (its own inverse).
    glm::dmat4 reflect(1.0);
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) reflect[c][r] -= 2.0 * n[r] * n[c];
    for (int r = 0; r < 3; ++r) reflect[3][r] = -2.0 * offset * n[r];
    const glm::dvec3 mirroredEye = glm::dvec3(reflect * glm::dvec4(eye, 1.0));

    // The camera's own clip space, applied to the mirror image of the scene: x, y and w as the
    // G-buffer's, so pass 1's pixel centres are exactly its pixels. Its depth is fitted anew to
    // what this pass draws (the mirror image lies further than the scene the camera's planes
    // were fitted to): z = a w + b, so that z / w runs from -1 to 1 between a far plane just
    // past the farthest mirrored corner and a near plane at 1e-4 of it, as the renderer's own
    // cameras (makeCameraUniforms). An orthographic camera (w = 1) keeps its own depth.
    glm::dmat4 mirrored = glm::dmat4(camera.clipFromWorld) * reflect;
    const Bounds real = scene_.worldBounds();
    const bool perspective = mirrored[0][3] != 0.0 || mirrored[1][3] != 0.0 || mirrored[2][3] != 0.0;
    if (!real.empty() && perspective) {
        double far = 0.0;
        for (int k = 0; k < 8; ++k) {
            const glm::dvec4 q((k & 1) ? real.max.x : real.min.x, (k & 2) ? real.max.y : real.min.y, (k & 4) ? real.max.z : real.min.z, 1.0);
            far = std::max(far, (mirrored * q).w);
        }
        if (far > 0.0) {
            far *= 1.001;
            const double near = far * 1e-4;
            const double b = -2.0 / (1.0 / near - 1.0 / far), a = 1.0 - b / far;
            for (int c = 0; c < 4; ++c) mirrored[c][2] = a * mirrored[c][3] + (c == 3 ? b : 0.0);
        }
    }
    const glm::mat4 clipFromWorld = glm::mat4(mirrored);
    const glm::vec4 plane{glm::vec3(n), float(offset)};
    const glm::vec3 mirroredEyeF(mirroredEye);

    // Pass 1: the reflected scene, everything behind the mirror's plane clipped away.
    const GLuint fb = view_.framebuffer.id();
    const float zero[4] = {0, 0, 0, 0};
    const float one = 1.0f;
    glClearNamedFramebufferfv(fb, GL_COLOR, 0, zero);
    glClearNamedFramebufferfv(fb, GL_COLOR, 1, zero);
    glClearNamedFramebufferfv(fb, GL_DEPTH, 0, &one);
    glBindFramebuffer(GL_FRAMEBUFFER, fb);
    glViewport(0, 0, target.width, target.height);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    // Culling stays off as in every pass (rooms seen from inside, panels from both sides), so
    // the reflection's reversed winding needs no glFrontFace change.
    glDisable(GL_CULL_FACE);
    glEnable(GL_CLIP_DISTANCE0);
    const GLuint p1 = mirroredProgram_.id();
    glUseProgram(p1);
    glProgramUniformMatrix4fv(p1, glGetUniformLocation(p1, "uClipFromWorld"), 1, GL_FALSE, &clipFromWorld[0][0]);
    glProgramUniform4fv(p1, glGetUniformLocation(p1, "uPlane"), 1, &plane.x);
    glProgramUniform3fv(p1, glGetUniformLocation(p1, "uMirroredEye"), 1, &mirroredEyeF.x);
    const std::size_t mirrorMesh = plane_->mesh;
    in.scene.draw(p1, [&](std::size_t mesh) { return mesh != mirrorMesh; });
    glDisable(GL_CLIP_DISTANCE0);
    glDisable(GL_DEPTH_TEST);

    // Pass 2: every mirror pixel takes what pass 1 saw at the same pixel.
    glBindFramebuffer(GL_FRAMEBUFFER, target.framebuffer.id());
    in.scene.bind();
    const GLuint p2 = resolveProgram_.id();
    glUseProgram(p2);
    glBindTextureUnit(1, in.gbuffer.position.id());
    glBindTextureUnit(2, in.gbuffer.normal.id());
    glBindTextureUnit(3, view_.radiance.id());
    glBindTextureUnit(4, view_.position.id());
    for (GLuint unit = 1; unit <= 4; ++unit) glBindSampler(unit, 0);
    glBindVertexArray(emptyVao_.id());
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

}  // namespace cubetrace
