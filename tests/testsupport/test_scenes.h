// Scenes that more than one test file builds.
#pragma once

#include <glm/gtc/matrix_transform.hpp>

#include <cubetrace/scene.h>

#include "scene/mesh_builder.h"

namespace cubetrace::test {

/// A plate seen almost edge-on from a probe at the origin, peeking out past the edge of a
/// nearer panel: from the probe it fills a sliver of the texel column beside the panel's edge
/// (tan 0.0008 .. 0.0070 of a 128² texel 0.0156 wide), which no texel centre meets, so the
/// probe stores sky there; a wall behind the panel. A mirror ball beside the plate sends rays
/// onto the plate's face.
inline Scene plateBesideAnEdge() {
    Scene s;
    s.name = "plate beside an edge";
    s.materials = {{.name = "panel", .baseColor = glm::vec4(0.7f, 0.7f, 0.2f, 1.0f)},
                   {.name = "plate", .baseColor = glm::vec4(0.2f, 0.6f, 0.8f, 1.0f)},
                   {.name = "wall", .baseColor = glm::vec4(0.8f)},
                   {.name = "chrome", .mirror = true}};
    const float c = 0.45f * (2.0f / 128.0f) * 1.8f;  // the plate's x: the sliver's wide end at 0.45 texel
    const glm::mat4 facingZ = glm::rotate(glm::mat4(1.0f), glm::radians(90.0f), glm::vec3(1, 0, 0));
    const glm::mat4 facingX = glm::rotate(glm::mat4(1.0f), glm::radians(-90.0f), glm::vec3(0, 0, 1));
    Mesh panel = makeQuad(1.5f, 2.0f);
    panel.name = "panel";
    panel.material = 0;
    panel.worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(-0.75f, 0.0f, -1.8f)) * facingZ;
    Mesh plate = makeQuad(1.2f, 14.2f);
    plate.name = "plate";
    plate.material = 1;
    plate.worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(c, 0.0f, -8.9f)) * facingX;
    Mesh wall = makeQuad(4.0f, 15.0f);
    wall.name = "wall";
    wall.material = 2;
    wall.worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(-3.0f, 0.0f, -8.5f)) * facingX;
    Mesh ball = makeUvSphere(0.35f, 64, 32);
    ball.name = "ball";
    ball.material = 3;
    ball.worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(1.2f, 0.0f, -2.8f));
    s.meshes = {std::move(panel), std::move(plate), std::move(wall), std::move(ball)};
    s.camera = {.position = glm::vec3(0.6f, 0.0f, -0.8f), .target = glm::vec3(1.2f, 0.0f, -2.8f), .fovYDegrees = 30.0f};
    return s;
}

}  // namespace cubetrace::test
