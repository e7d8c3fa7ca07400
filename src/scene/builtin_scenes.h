// The geometry of the built-in scenes that tests and analytic checks depend on: a test that
// needs "the sphere of sphere-room" reads it here instead of repeating a number. Internal to
// src/ (the public entry points are builtinScenes() and makeBuiltinScene() in scene.h).
// All units are metres, +Y is up.
#pragma once

#include <array>
#include <cstddef>
#include <string_view>

#include <glm/glm.hpp>

#include <cubetrace/scene.h>

namespace cubetrace::builtin {

// ---- sphere-room: a mirror sphere in a closed room ---------------------------------------
inline constexpr std::string_view kSphereRoomMirrorName = "mirror-sphere";
inline constexpr glm::vec3 kSphereRoomSphereCenter{0.0f, 0.0f, 0.0f};
inline constexpr float kSphereRoomSphereRadius = 1.0f;
/// 128 x 64: each edge spans pi / 64, so edge midpoints lie (pi / 64)^2 / 8 = 3.0e-4 radii
/// inside the true sphere, and cell centres at most about twice that (both directions add).
inline constexpr int kSphereRoomSphereSegments = 128;
inline constexpr int kSphereRoomSphereRings = 64;
inline constexpr glm::vec3 kSphereRoomHalfExtents{5.0f, 3.0f, 5.0f};
/// The sphere's centre sits 1.2 m above the floor: floor at y = -1.2, ceiling at y = 4.8.
inline constexpr glm::vec3 kSphereRoomCenter{0.0f, 1.8f, 0.0f};
inline constexpr float kSphereRoomFloorY = kSphereRoomCenter.y - kSphereRoomHalfExtents.y;
/// Mesh names of the six room walls, in RoomWall order; each has its own textured material.
inline constexpr std::array<std::string_view, 6> kRoomWallNames = {"wall-north", "wall-south", "wall-east",
                                                                    "wall-west",  "floor",      "ceiling"};

// ---- torus: a tilted mirror torus that reflects its own inner side, under open sky -------------------------
inline constexpr std::string_view kTorusMirrorName = "mirror-torus";
inline constexpr glm::vec3 kTorusCenter{0.0f, 1.75f, 0.0f};
/// makeTransform's rotation of the torus (about X, then Y, then Z): upright, turned, rolled.
inline constexpr glm::vec3 kTorusRotationDegrees{90.0f, 35.0f, 15.0f};
inline constexpr float kTorusMajorRadius = 1.2f;
inline constexpr float kTorusMinorRadius = 0.45f;
inline constexpr int kTorusSegments = 96;
inline constexpr int kTorusSides = 48;

// ---- panel: a large freeform mirror panel -------------------------------------------------
inline constexpr std::string_view kPanelMirrorName = "mirror-panel";
/// Where the panel's parameter centre (x = y = 0, where its height field is 0) lies; it faces +Z.
inline constexpr glm::vec3 kPanelCenter{0.0f, 1.5f, 0.0f};
inline constexpr float kPanelWidth = 4.0f;
inline constexpr float kPanelHeight = 2.5f;

// ---- occluders: a mirror ellipsoid fenced in by pillars -----------------------------------
inline constexpr std::string_view kOccludersMirrorName = "mirror-ellipsoid";
inline constexpr glm::vec3 kEllipsoidCenter{0.0f, 1.2f, 0.0f};
/// A unit uv sphere scaled by these semi-axes in worldFromObject.
inline constexpr glm::vec3 kEllipsoidRadii{1.6f, 0.8f, 0.8f};
inline constexpr int kPillarCount = 6;
inline constexpr float kPillarRadius = 0.2f;
/// Pillars stand on the ellipse x^2 / a^2 + z^2 / b^2 = 1 (a, b below), 60 degrees apart.
inline constexpr float kPillarRingX = 2.2f;
inline constexpr float kPillarRingZ = 1.35f;

// ---- planar: an upright flat mirror ----------------------------------------------------------
inline constexpr std::string_view kPlanarMirrorName = "mirror-planar";
inline constexpr glm::vec3 kPlanarMirrorCenter{0.0f, 1.15f, 0.0f};
inline constexpr glm::vec3 kPlanarMirrorNormal{0.0f, 0.0f, 1.0f};
inline constexpr float kPlanarMirrorWidth = 2.0f;
inline constexpr float kPlanarMirrorHeight = 1.5f;

// ---- dense: a mirror sphere among about a million triangles ---------------------------------
inline constexpr std::string_view kDenseMirrorName = "mirror-sphere";
inline constexpr glm::vec3 kDenseSphereCenter{0.0f, 1.2f, 0.0f};
inline constexpr float kDenseSphereRadius = 1.0f;
inline constexpr std::size_t kDenseMinTriangles = 900'000;
inline constexpr std::size_t kDenseMaxTriangles = 1'200'000;

// ---- trim: chrome trim on a car's hood seen from the driver's seat (glare checks) --------------
/// The chrome material of the trim strip, the emblem and the wing-mirror cap.
inline constexpr std::string_view kTrimChromeName = "chrome";
/// The driver's eye point and where it looks: the scene's camera.
inline constexpr glm::vec3 kTrimEye{-0.37f, 1.2f, 0.3f};
inline constexpr glm::vec3 kTrimLook{-0.15f, 0.8f, -2.5f};
inline constexpr float kTrimFovDegrees = 60.0f;

// ---- orbit: a mirror sphere with a box circling it (the dynamic scene) ------------------------
inline constexpr std::string_view kOrbitMirrorName = "mirror-sphere";
/// The mesh setOrbitTime moves: a box that circles the sphere, always turned to face it.
inline constexpr std::string_view kOrbitMovingName = "orbiter";
inline constexpr glm::vec3 kOrbitSphereCenter{0.0f, 1.2f, 0.0f};
inline constexpr float kOrbitSphereRadius = 1.0f;
/// The orbiter's centre stays on this horizontal circle about the sphere's vertical axis,
/// 0.65 m clear of the sphere (the box reaches 0.35 m from its centre in XZ), at the sphere's height.
inline constexpr float kOrbitRadius = 2.0f;
inline constexpr glm::vec3 kOrbiterHalfExtents{0.25f, 0.25f, 0.25f};
/// One revolution every 8 s: at 60 frames per second the box moves 0.75 degrees (2.6 cm) a
/// frame, slow enough to follow in the viewer; 500 frames at 1/60 s go once round.
inline constexpr float kOrbitPeriodSeconds = 8.0f;


// ---- the scenes, one builder each ------------------------------------------------------------
Scene makeSphereRoomScene();
Scene makeTorusScene();
Scene makePanelScene();
Scene makeOccludersScene();
Scene makePlanarScene();
Scene makeDenseScene();
/// The orbit scene with its orbiter where it is at `seconds` (setOrbitTime).
Scene makeOrbitScene(float seconds = 0.0f);
Scene makeTrimScene();

/// Where the orbiter is at `seconds`: at angle 2 pi t / kOrbitPeriodSeconds on the circle of
/// kOrbitRadius about the sphere, starting on +X, turning counter-clockwise seen from above,
/// and yawed so one face always looks at the sphere.
glm::mat4 orbiterWorldFromObject(float seconds);

/// Moves the orbiter of an orbit scene to its place at `seconds`. The caller then tells the
/// renderer (Renderer::sceneChanged). Throws Error(Usage) when the scene has no orbiter.
void setOrbitTime(Scene& scene, float seconds);

}  // namespace cubetrace::builtin
