// The viewer's camera moves: orbit keeps distance and height, fly moves camera and target
// together, look turns the view and never flips over the pole.
#include <cmath>

#include <gtest/gtest.h>

#include "camera_control.h"

namespace cubetrace::viewer {
namespace {

Camera start() { return {.position = {0.0f, 2.0f, 5.0f}, .target = {0.0f, 1.0f, 0.0f}, .up = {0.0f, 1.0f, 0.0f}}; }

void expectNear(const glm::vec3& a, const glm::vec3& b, float eps = 1e-5f) {
    EXPECT_NEAR(a.x, b.x, eps);
    EXPECT_NEAR(a.y, b.y, eps);
    EXPECT_NEAR(a.z, b.z, eps);
}

TEST(ViewerCamera, OrbitTurnsAboutTheTargetCounterClockwiseFromAbove) {
    Camera c = start();
    orbitCamera(c, 90.0f);
    // From +Z a quarter turn counter-clockwise seen from above (+Y) lands on +X.
    expectNear(c.position, {5.0f, 2.0f, 0.0f});
    expectNear(c.target, start().target);
    orbitCamera(c, 270.0f);
    expectNear(c.position, start().position, 1e-4f);
}

TEST(ViewerCamera, FlyMovesCameraAndTargetTogether) {
    Camera c = start();
    const CameraFrame f = cameraFrame(c);
    flyCamera(c, 1.0f, 2.0f, 0.5f);
    const glm::vec3 d = f.forward + 2.0f * f.right + 0.5f * glm::vec3(0, 1, 0);
    expectNear(c.position, start().position + d);
    expectNear(c.target, start().target + d);
    EXPECT_GT(f.right.x, 0.9f);  // looking down -Z, right is +X
}

TEST(ViewerCamera, LookTurnsTheViewAndKeepsTheTargetDistance) {
    Camera c = start();
    const float distance = glm::length(c.target - c.position);
    lookCamera(c, 90.0f, 0.0f);  // yaw left: from looking at -Z to looking at -X
    expectNear(c.position, start().position);
    EXPECT_NEAR(glm::length(c.target - c.position), distance, 1e-4f);
    EXPECT_LT(cameraFrame(c).forward.x, -0.9f);
    const float before = glm::degrees(std::asin(cameraFrame(c).forward.y));
    lookCamera(c, 0.0f, 10.0f);  // pitch up by 10 degrees
    EXPECT_NEAR(glm::degrees(std::asin(cameraFrame(c).forward.y)), before + 10.0f, 1e-3f);
}

TEST(ViewerCamera, APlanViewHasAFrameAndMoves) {
    // Looking straight down its up axis: the frame is the image's (north, -Z, at the top), as
    // render draws it; it was NaN, and the first step turned the camera's position into NaN.
    Camera c{.position = {0.0f, 6.0f, 0.0f}, .target = {0.0f, 1.0f, 0.0f}, .up = {0.0f, 1.0f, 0.0f}};
    const CameraFrame f = cameraFrame(c);
    expectNear(f.forward, {0.0f, -1.0f, 0.0f});
    expectNear(f.up, {0.0f, 0.0f, -1.0f});
    expectNear(f.right, {1.0f, 0.0f, 0.0f});
    flyCamera(c, 0.0f, 1.0f, 0.0f);
    expectNear(c.position, {1.0f, 6.0f, 0.0f});
    lookCamera(c, 10.0f, -20.0f);
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(std::isfinite(c.target[k]));
    EXPECT_NEAR(glm::length(c.target - c.position), 5.0f, 1e-4f);
}

TEST(ViewerCamera, LookNeverPassesThePoles) {
    Camera c = start();
    lookCamera(c, 0.0f, 500.0f);
    const float fromUp = glm::degrees(std::acos(cameraFrame(c).forward.y));
    EXPECT_NEAR(fromUp, 1.0f, 1e-2f);
    lookCamera(c, 0.0f, -500.0f);
    EXPECT_NEAR(glm::degrees(std::acos(cameraFrame(c).forward.y)), 179.0f, 1e-2f);
    EXPECT_TRUE(std::isfinite(c.target.x) && std::isfinite(c.target.y) && std::isfinite(c.target.z));
}

}  // namespace
}  // namespace cubetrace::viewer
