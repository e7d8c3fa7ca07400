#include "camera_control.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace cubetrace::viewer {

namespace {
glm::vec3 rotate(const glm::vec3& v, const glm::vec3& axis, float degrees) {
    return glm::vec3(glm::rotate(glm::mat4(1.0f), glm::radians(degrees), axis) * glm::vec4(v, 0.0f));
}
}  // namespace

CameraFrame cameraFrame(const Camera& camera) {
    const glm::vec3 forward = glm::normalize(camera.target - camera.position);
    // The image's up (Camera::imageUp): a plan view looking along `up` has a frame too.
    const glm::vec3 right = glm::normalize(glm::cross(forward, glm::normalize(camera.imageUp())));
    return {forward, right, glm::cross(right, forward)};
}

void orbitCamera(Camera& camera, float degrees) {
    camera.position = camera.target + rotate(camera.position - camera.target, glm::normalize(camera.up), degrees);
}

void flyCamera(Camera& camera, float forward, float right, float up) {
    const CameraFrame f = cameraFrame(camera);
    const glm::vec3 d = forward * f.forward + right * f.right + up * glm::normalize(camera.up);
    camera.position += d;
    camera.target += d;
}

void lookCamera(Camera& camera, float yawDegrees, float pitchDegrees) {
    const glm::vec3 up = glm::normalize(camera.up);
    const float distance = glm::length(camera.target - camera.position);
    const CameraFrame frame = cameraFrame(camera);
    glm::vec3 forward = rotate(frame.forward, up, yawDegrees);
    // Pitch, kept between 1 and 179 degrees from the up axis (the frame degenerates at 0 and 180).
    const float fromUp = glm::degrees(std::acos(std::clamp(glm::dot(forward, up), -1.0f, 1.0f)));
    const float pitch = std::clamp(pitchDegrees, fromUp - 179.0f, fromUp - 1.0f);
    // Looking along the up axis (a plan view), forward x up is 0: the frame's right, turned by the yaw.
    const glm::vec3 across = glm::cross(forward, up);
    const glm::vec3 right = glm::length(across) > 1e-4f ? glm::normalize(across) : rotate(frame.right, up, yawDegrees);
    forward = glm::normalize(rotate(forward, right, pitch));
    camera.target = camera.position + forward * distance;
}

}  // namespace cubetrace::viewer
