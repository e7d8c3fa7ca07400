// Camera moves of the viewer (keys, mouse and scripts share them), on the scene's own Camera:
// position, target and up. The target stays at the same distance in front of the camera, so
// orbiting after flying turns about the point the camera looks at.
#pragma once

#include <cubetrace/scene.h>

namespace cubetrace::viewer {

/// Turns the camera about its target, around the up axis (degrees, counter-clockwise seen from
/// above).
void orbitCamera(Camera& camera, float degrees);

/// Moves camera and target together: `forward` along the view direction, `right` along
/// view x up, `up` along the up axis (world units).
void flyCamera(Camera& camera, float forward, float right, float up);

/// Turns the view direction: `yawDegrees` about the up axis, `pitchDegrees` about the camera's
/// right axis, never closer than 1 degree to straight up or down.
void lookCamera(Camera& camera, float yawDegrees, float pitchDegrees);

/// The camera's orthonormal frame: forward (towards the target), right, and up (orthogonal
/// to both; the camera's up vector need not be).
struct CameraFrame {
    glm::vec3 forward, right, up;
};
CameraFrame cameraFrame(const Camera& camera);

}  // namespace cubetrace::viewer
