// The built-in procedural scenes. Each is small enough to read at a glance and built to
// exercise one difficulty of mirror reflections; the geometry tests depend on lives in
// builtin_scenes.h.
#include "scene/builtin_scenes.h"

#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include <cubetrace/error.h>

#include "scene/mesh_builder.h"

namespace cubetrace {

namespace builtin {

namespace {

// Collects meshes, materials and textures and hands out their indices.
class SceneBuilder {
public:
    explicit SceneBuilder(std::string_view name) { scene_.name = std::string(name); }

    int texture(Texture t, std::string name) {
        t.name = std::move(name);
        scene_.textures.push_back(std::move(t));
        return int(scene_.textures.size()) - 1;
    }

    int material(Material m) {
        scene_.materials.push_back(std::move(m));
        return int(scene_.materials.size()) - 1;
    }
    int colored(std::string name, glm::vec3 linear) { return material({.name = std::move(name), .baseColor = glm::vec4(linear, 1.0f)}); }
    int textured(std::string name, int textureIndex) { return material({.name = std::move(name), .texture = textureIndex}); }
    int mirror(std::string name, glm::vec3 reflectance) {
        return material({.name = std::move(name), .mirror = true, .reflectance = reflectance});
    }

    Mesh& mesh(Mesh m, std::string name, int materialIndex, const glm::mat4& worldFromObject) {
        m.name = std::move(name);
        m.material = materialIndex;
        m.worldFromObject = worldFromObject;
        scene_.meshes.push_back(std::move(m));
        return scene_.meshes.back();
    }

    // A square checkered floor of `size` metres centred under the origin at y = 0, with
    // one-metre squares of 16 texels baked into the texture (uvs stay in [0, 1]).
    void floor(int size, glm::vec3 a, glm::vec3 b) {
        const int tex = texture(makeCheckerTexture({.size = 16 * size, .cells = size, .colorA = a, .colorB = b}), "floor-checker");
        mesh(makeQuad(float(size), float(size)), "floor", textured("floor", tex), glm::mat4(1.0f));
    }

    Scene& scene() { return scene_; }
    Scene take() { return std::move(scene_); }

private:
    Scene scene_;
};

glm::mat4 at(glm::vec3 translation, float yawDegrees = 0.0f) {
    return makeTransform({.translation = translation, .rotationDegrees = {0.0f, yawDegrees, 0.0f}});
}

// Colours of the props, linear RGB: saturated enough to tell apart in a reflection.
constexpr glm::vec3 kRed{0.75f, 0.08f, 0.06f}, kGreen{0.08f, 0.55f, 0.12f}, kBlue{0.06f, 0.15f, 0.75f},
    kYellow{0.8f, 0.6f, 0.05f}, kOrange{0.85f, 0.3f, 0.04f}, kPurple{0.4f, 0.08f, 0.55f},
    kWhite{0.8f, 0.8f, 0.8f}, kDarkGrey{0.08f, 0.08f, 0.08f};

}  // namespace

Scene makeSphereRoomScene() {
    SceneBuilder b("sphere-room");
    // One hue per wall, floor and ceiling included, each with its own variant marker.
    const glm::vec3 hues[kRoomWallCount] = {
        {0.70f, 0.16f, 0.10f},  // north: red
        {0.12f, 0.25f, 0.75f},  // south: blue
        {0.14f, 0.55f, 0.18f},  // east: green
        {0.75f, 0.60f, 0.08f},  // west: yellow
        {0.45f, 0.33f, 0.22f},  // floor: brown
        {0.55f, 0.65f, 0.70f},  // ceiling: pale grey-blue
    };
    std::array<Mesh, kRoomWallCount> walls = makeRoom(kSphereRoomHalfExtents);
    for (int i = 0; i < kRoomWallCount; ++i) {
        const std::string name(kRoomWallNames[std::size_t(i)]);
        const int tex = b.texture(makeWallTexture(hues[i], i), name);
        b.mesh(std::move(walls[std::size_t(i)]), name, b.textured(name, tex), at(kSphereRoomCenter));
    }

    b.mesh(makeUvSphere(kSphereRoomSphereRadius, kSphereRoomSphereSegments, kSphereRoomSphereRings),
           std::string(kSphereRoomMirrorName), b.mirror("chrome", glm::vec3(0.9f)), at(kSphereRoomSphereCenter));

    // Boxes resting on the floor around the sphere (none between the camera and the sphere).
    struct Prop {
        const char* name;
        glm::vec3 halfExtents;
        glm::vec2 xz;
        float yaw;
        glm::vec3 color;
    };
    const Prop boxes[] = {
        {"box-red", {0.35f, 0.35f, 0.35f}, {1.9f, 0.9f}, 20.0f, kRed},
        {"box-green", {0.3f, 0.6f, 0.3f}, {-2.0f, -0.6f}, -15.0f, kGreen},
        {"box-blue", {0.5f, 0.25f, 0.4f}, {0.6f, -2.3f}, 35.0f, kBlue},
        {"box-orange", {0.25f, 0.25f, 0.25f}, {-1.4f, 1.7f}, 10.0f, kOrange},
    };
    for (const Prop& p : boxes) {
        b.mesh(makeBox(p.halfExtents), p.name, b.colored(p.name, p.color),
               at({p.xz.x, kSphereRoomFloorY + p.halfExtents.y, p.xz.y}, p.yaw));
    }

    Scene& s = b.scene();
    s.camera = {.position = {0.8f, 1.0f, 3.3f}, .target = kSphereRoomSphereCenter, .fovYDegrees = 45.0f};
    s.light = {.direction = glm::normalize(glm::vec3(-0.3f, -1.0f, -0.5f)), .color = glm::vec3(0.9f, 0.87f, 0.8f)};
    // A closed room: walls facing away from the light live on ambient alone, so it is generous.
    s.ambient = glm::vec3(0.25f);
    return b.take();
}

Scene makeTorusScene() {
    SceneBuilder b("torus");
    b.floor(32, glm::vec3(0.7f), glm::vec3(0.25f));
    // Stood up (+90 about X), turned 35 degrees away from the camera and rolled 15: the
    // camera looks through the hole at the inner side of the ring, which reflects the inner
    // side opposite it, over and over.
    b.mesh(makeTorus(kTorusMajorRadius, kTorusMinorRadius, kTorusSegments, kTorusSides), std::string(kTorusMirrorName),
           b.mirror("chrome-warm", glm::vec3(0.92f, 0.88f, 0.78f)),
           makeTransform({.translation = kTorusCenter, .rotationDegrees = kTorusRotationDegrees}));

    b.mesh(makeBox(glm::vec3(0.4f)), "box-red", b.colored("box-red", kRed), at({2.4f, 0.4f, 0.6f}, 25.0f));
    b.mesh(makeBox({0.3f, 0.7f, 0.3f}), "box-blue", b.colored("box-blue", kBlue), at({-2.3f, 0.7f, -0.8f}, -10.0f));
    b.mesh(makeUvSphere(0.5f, 64, 32), "sphere-green", b.colored("sphere-green", kGreen), at({0.4f, 0.5f, -2.4f}));
    b.mesh(makeCylinder(0.3f, 1.2f, 48, true), "cylinder-yellow", b.colored("cylinder-yellow", kYellow),
           at({-1.6f, 0.6f, 1.9f}));
    b.mesh(makeUvSphere(0.35f, 48, 24), "sphere-white", b.colored("sphere-white", kWhite), at({1.9f, 0.35f, 2.1f}));

    Scene& s = b.scene();
    s.camera = {.position = {0.6f, 2.4f, 5.0f}, .target = kTorusCenter, .fovYDegrees = 45.0f};
    s.light = {.direction = glm::normalize(glm::vec3(-0.4f, -1.0f, -0.3f)), .color = glm::vec3(1.0f)};
    s.ambient = glm::vec3(0.2f);
    // The centre of the hole: inside the torus' bounds, outside its surface.
    return b.take();
}

Scene makePanelScene() {
    SceneBuilder b("panel");
    b.floor(24, glm::vec3(0.65f, 0.62f, 0.55f), glm::vec3(0.2f, 0.22f, 0.25f));
    const FreeformPanelDesc panel{.width = kPanelWidth, .height = kPanelHeight, .columns = 128, .rows = 80};
    b.mesh(makeFreeformPanel(panel), std::string(kPanelMirrorName), b.mirror("chrome", glm::vec3(0.9f, 0.9f, 0.92f)),
           at(kPanelCenter));

    // A row of props in front of the panel, low enough that the camera sees the panel's
    // centre over them; the convex panel shows all of them.
    b.mesh(makeBox(glm::vec3(0.3f)), "box-red", b.colored("box-red", kRed), at({-2.0f, 0.3f, 1.6f}, 15.0f));
    b.mesh(makeCylinder(0.25f, 0.9f, 48, true), "cylinder-green", b.colored("cylinder-green", kGreen),
           at({-1.2f, 0.45f, 2.0f}));
    b.mesh(makeUvSphere(0.35f, 64, 32), "sphere-blue", b.colored("sphere-blue", kBlue), at({-0.4f, 0.35f, 1.5f}));
    b.mesh(makeBox({0.25f, 0.5f, 0.25f}), "box-yellow", b.colored("box-yellow", kYellow), at({0.45f, 0.5f, 1.9f}, -20.0f));
    b.mesh(makeCylinder(0.2f, 1.1f, 48, true), "cylinder-orange", b.colored("cylinder-orange", kOrange),
           at({1.2f, 0.55f, 1.5f}));
    b.mesh(makeUvSphere(0.3f, 64, 32), "sphere-purple", b.colored("sphere-purple", kPurple), at({2.0f, 0.3f, 1.8f}));

    // A textured wall behind the camera gives the panel something asymmetric to distort.
    const int tex = b.texture(makeWallTexture({0.14f, 0.55f, 0.18f}, 2), "wall-south");
    b.mesh(makeQuad(16.0f, 5.0f), "wall-south", b.textured("wall-south", tex),
           makeTransform({.translation = {0.0f, 2.5f, 8.0f}, .rotationDegrees = {90.0f, 180.0f, 0.0f}}));

    Scene& s = b.scene();
    s.camera = {.position = {1.0f, 1.9f, 5.6f}, .target = kPanelCenter, .fovYDegrees = 45.0f};
    s.light = {.direction = glm::normalize(glm::vec3(-0.3f, -1.0f, -0.6f)), .color = glm::vec3(1.0f)};
    s.ambient = glm::vec3(0.2f);
    return b.take();
}

Scene makeOccludersScene() {
    SceneBuilder b("occluders");
    b.floor(16, glm::vec3(0.7f, 0.7f, 0.72f), glm::vec3(0.3f, 0.3f, 0.28f));
    // A unit sphere stretched by worldFromObject: the mesh's normals stay those of the unit
    // sphere (object space) and the renderer applies the inverse transpose.
    b.mesh(makeUvSphere(1.0f, 128, 64), std::string(kOccludersMirrorName), b.mirror("chrome", glm::vec3(0.9f)),
           makeTransform({.translation = kEllipsoidCenter, .scale = kEllipsoidRadii}));

    // Pillars 0.4 m or less from the ellipsoid: seen from its centre each hides a wedge of the
    // scene, and the props placed in those wedges are visible only from the mirror's ends.
    const int pillarMaterial = b.colored("pillar", glm::vec3(0.6f, 0.58f, 0.52f));
    const Mesh pillar = makeCylinder(kPillarRadius, 3.0f, 48, true);
    glm::vec2 pillarXz[kPillarCount];
    for (int k = 0; k < kPillarCount; ++k) {
        const double a = 2.0 * std::numbers::pi * k / kPillarCount;
        pillarXz[k] = {float(kPillarRingX * std::cos(a)), float(kPillarRingZ * std::sin(a))};
        b.mesh(pillar, "pillar-" + std::to_string(k), pillarMaterial, at({pillarXz[k].x, 1.5f, pillarXz[k].y}));
    }
    // Hidden props, each smaller than its pillar's shadow: radius <= 0.8 * distance factor * pillar radius.
    const glm::vec2 sphereXz = 1.8f * pillarXz[0], boxXz = 2.0f * pillarXz[2], cylinderXz = 2.0f * pillarXz[4];
    b.mesh(makeUvSphere(0.28f, 64, 32), "hidden-sphere-red", b.colored("hidden-sphere-red", kRed),
           at({sphereXz.x, 1.0f, sphereXz.y}));
    b.mesh(makeBox(glm::vec3(0.22f)), "hidden-box-green", b.colored("hidden-box-green", kGreen),
           at({boxXz.x, 0.22f, boxXz.y}, 45.0f));
    b.mesh(makeCylinder(0.25f, 1.0f, 48, true), "hidden-cylinder-blue", b.colored("hidden-cylinder-blue", kBlue),
           at({cylinderXz.x, 0.5f, cylinderXz.y}));
    // One prop in plain view of the centre, between the two back pillars.
    b.mesh(makeUvSphere(0.4f, 64, 32), "sphere-yellow", b.colored("sphere-yellow", kYellow), at({0.0f, 0.4f, -3.5f}));

    // Distant walls all round (no ceiling), textured so a wrong reflection of them is obvious.
    const struct {
        const char* name;
        glm::vec3 hue;
        glm::vec3 position;
        float width;
        float yaw;  // the quad stands up facing +Z, then turns about Y to face the centre
    } walls[] = {
        {"wall-north", {0.70f, 0.16f, 0.10f}, {0.0f, 2.0f, -6.0f}, 14.0f, 0.0f},
        {"wall-east", {0.14f, 0.55f, 0.18f}, {7.0f, 2.0f, 0.5f}, 13.0f, -90.0f},
        {"wall-west", {0.12f, 0.25f, 0.75f}, {-7.0f, 2.0f, 0.5f}, 13.0f, 90.0f},
        {"wall-south", {0.75f, 0.60f, 0.08f}, {0.0f, 2.0f, 7.0f}, 14.0f, 180.0f},
    };
    int variant = 0;
    for (const auto& w : walls) {
        const int tex = b.texture(makeWallTexture(w.hue, variant++), w.name);
        b.mesh(makeQuad(w.width, 4.0f), w.name, b.textured(w.name, tex),
               makeTransform({.translation = w.position, .rotationDegrees = {90.0f, w.yaw, 0.0f}}));
    }

    Scene& s = b.scene();
    s.camera = {.position = {0.6f, 2.0f, 5.2f}, .target = kEllipsoidCenter, .fovYDegrees = 45.0f};
    s.light = {.direction = glm::normalize(glm::vec3(-0.3f, -1.0f, -0.5f)), .color = glm::vec3(1.0f)};
    s.ambient = glm::vec3(0.2f);
    return b.take();
}

Scene makePlanarScene() {
    SceneBuilder b("planar");
    b.floor(16, glm::vec3(0.7f), glm::vec3(0.3f));
    // makeQuad faces +Y; +90 degrees about X stands it up facing +Z with its texture's top up.
    b.mesh(makeQuad(kPlanarMirrorWidth, kPlanarMirrorHeight), std::string(kPlanarMirrorName),
           b.mirror("silver", glm::vec3(0.9f)),
           makeTransform({.translation = kPlanarMirrorCenter, .rotationDegrees = {90.0f, 0.0f, 0.0f}}));
    // A dark frame 5 mm behind the glass, 6 cm wider on every side.
    b.mesh(makeBox({0.5f * kPlanarMirrorWidth + 0.06f, 0.5f * kPlanarMirrorHeight + 0.06f, 0.03f}), "mirror-frame",
           b.colored("frame", kDarkGrey), at(kPlanarMirrorCenter - glm::vec3(0.0f, 0.0f, 0.035f)));

    b.mesh(makeBox(glm::vec3(0.3f)), "box-red", b.colored("box-red", kRed), at({-0.8f, 0.3f, 1.5f}, 30.0f));
    b.mesh(makeUvSphere(0.4f, 64, 32), "sphere-blue", b.colored("sphere-blue", kBlue), at({0.9f, 0.4f, 1.9f}));
    b.mesh(makeCylinder(0.25f, 1.0f, 48, true), "cylinder-green", b.colored("cylinder-green", kGreen),
           at({-0.1f, 0.5f, 2.9f}));
    // A textured wall behind the camera, so the mirror shows an asymmetric pattern whose
    // left-right flip can be checked.
    const int tex = b.texture(makeWallTexture({0.75f, 0.60f, 0.08f}, 3), "wall-south");
    b.mesh(makeQuad(12.0f, 4.0f), "wall-south", b.textured("wall-south", tex),
           makeTransform({.translation = {0.0f, 2.0f, 7.0f}, .rotationDegrees = {90.0f, 180.0f, 0.0f}}));

    Scene& s = b.scene();
    s.camera = {.position = {1.3f, 1.7f, 4.8f}, .target = kPlanarMirrorCenter, .fovYDegrees = 45.0f};
    s.light = {.direction = glm::normalize(glm::vec3(-0.3f, -1.0f, -0.5f)), .color = glm::vec3(1.0f)};
    s.ambient = glm::vec3(0.2f);
    return b.take();
}

Scene makeDenseScene() {
    SceneBuilder b("dense");
    b.floor(20, glm::vec3(0.7f), glm::vec3(0.3f));
    b.mesh(makeUvSphere(kDenseSphereRadius, 128, 64), std::string(kDenseMirrorName), b.mirror("chrome", glm::vec3(0.9f)),
           at(kDenseSphereCenter));

    // 62 objects of about 16 k triangles each on three rings: 12 + 20 + 30 objects, so
    // 31 spheres (16 128) + 31 tori (16 384) + mirror (16 128) + floor = 1 024 002 triangles.
    // Two template meshes are built once and copied: building stays in the tens of ms.
    const Mesh sphere = makeUvSphere(0.5f, 128, 64);
    const Mesh torus = makeTorus(0.5f, 0.18f, 128, 64);
    const glm::vec3 palette[] = {kRed, kGreen, kBlue, kYellow, kOrange, kPurple};
    int materials[6];
    for (int i = 0; i < 6; ++i) materials[i] = b.colored("dense-color-" + std::to_string(i), palette[i]);
    const struct {
        float radius;
        int count;
    } rings[] = {{4.0f, 12}, {6.0f, 20}, {8.0f, 30}};
    int index = 0;
    for (const auto& ring : rings) {
        for (int k = 0; k < ring.count; ++k, ++index) {
            // Half a step off the +Z axis, so the camera on that axis looks between objects.
            const double a = 2.0 * std::numbers::pi * (k + 0.5) / ring.count;
            const glm::vec3 p(float(ring.radius * std::sin(a)), 0.0f, float(ring.radius * std::cos(a)));
            const std::string n = std::to_string(index);
            if (index % 2 == 0) {
                b.mesh(sphere, "dense-sphere-" + n, materials[index % 6], at(p + glm::vec3(0.0f, 0.5f, 0.0f)));
            } else {
                // Standing upright, facing the mirror.
                b.mesh(torus, "dense-torus-" + n, materials[index % 6],
                       makeTransform({.translation = p + glm::vec3(0.0f, 0.7f, 0.0f),
                                      .rotationDegrees = {90.0f, float(glm::degrees(a)), 0.0f}}));
            }
        }
    }

    Scene& s = b.scene();
    s.camera = {.position = {0.0f, 2.0f, 3.3f}, .target = kDenseSphereCenter, .fovYDegrees = 45.0f};
    s.light = {.direction = glm::normalize(glm::vec3(-0.3f, -1.0f, -0.5f)), .color = glm::vec3(1.0f)};
    s.ambient = glm::vec3(0.2f);
    return b.take();
}

Scene makeOrbitScene(float seconds) {
    SceneBuilder b("orbit");
    b.floor(16, glm::vec3(0.7f), glm::vec3(0.3f));
    b.mesh(makeUvSphere(kOrbitSphereRadius, 128, 64), std::string(kOrbitMirrorName), b.mirror("chrome", glm::vec3(0.9f)),
           at(kOrbitSphereCenter));
    // The box is the one thing that moves; the static props give the reflection fixed
    // landmarks, so a stale probe (one not re-baked after the move) shows as a box in the
    // wrong place against them.
    b.mesh(makeBox(kOrbiterHalfExtents), std::string(kOrbitMovingName), b.colored("orbiter", kRed),
           orbiterWorldFromObject(seconds));
    b.mesh(makeCylinder(0.3f, 1.4f, 48, true), "cylinder-green", b.colored("cylinder-green", kGreen),
           at({-3.2f, 0.7f, -1.5f}));
    b.mesh(makeUvSphere(0.45f, 64, 32), "sphere-blue", b.colored("sphere-blue", kBlue), at({2.8f, 0.45f, -2.6f}));
    b.mesh(makeBox({0.4f, 0.3f, 0.4f}), "box-yellow", b.colored("box-yellow", kYellow), at({0.3f, 0.3f, -3.6f}, 25.0f));

    Scene& s = b.scene();
    // Above the orbit plane, so the orbiter never passes between the camera and the sphere's
    // centre: the camera sees the sphere over it and the box in front of and behind it.
    s.camera = {.position = {0.0f, 2.7f, 5.2f}, .target = kOrbitSphereCenter, .fovYDegrees = 45.0f};
    s.light = {.direction = glm::normalize(glm::vec3(-0.3f, -1.0f, -0.5f)), .color = glm::vec3(1.0f)};
    s.ambient = glm::vec3(0.2f);
    return b.take();
}

Scene makeTrimScene() {
    SceneBuilder b("trim");
    b.floor(40, glm::vec3(0.45f), glm::vec3(0.3f));
    // The car, from the driver's seat: a hood and a dashboard in front, the windscreen's frame
    // (its glass left out: it would only dim the sun) and a roof over the driver. Units metres,
    // the car points to -Z.
    const int paint = b.colored("paint", glm::vec3(0.16f, 0.22f, 0.34f));
    const int trimDark = b.colored("interior", glm::vec3(0.12f));
    // No two boxes share a face plane: exact ties in a BVH walk make its order, and so its
    // bytes, depend on rounding.
    b.mesh(makeBox({0.84f, 0.4f, 0.84f}), "hood", paint, at({0.0f, 0.45f, -1.76f}));
    b.mesh(makeBox({0.86f, 0.16f, 0.28f}), "dashboard", trimDark, at({0.0f, 0.72f, -0.62f}));
    b.mesh(makeBox({0.87f, 0.03f, 0.05f}), "cowl", paint, at({0.0f, 0.875f, -0.92f}));
    b.mesh(makeBox({0.8f, 0.03f, 0.06f}), "roof-header", paint, at({0.0f, 1.47f, -0.22f}));
    b.mesh(makeBox({0.8f, 0.03f, 0.65f}), "roof", paint, at({0.0f, 1.52f, 0.45f}));
    // A-pillars: from the cowl's ends up and back to the header's, leaning 52 degrees back.
    for (const float x : {-0.79f, 0.79f}) {
        const glm::vec3 lo(x, 0.9f, -0.9f), hi(x * 0.97f, 1.47f, -0.22f);
        const float lean = float(glm::degrees(std::atan2(hi.z - lo.z, hi.y - lo.y)));
        b.mesh(makeBox({0.035f, 0.5f * glm::length(hi - lo), 0.045f}), x < 0.0f ? "pillar-left" : "pillar-right", paint,
               makeTransform({.translation = 0.5f * (lo + hi), .rotationDegrees = {-lean, 0.0f, 0.0f}}));
    }
    // The chrome: a trim strip bowed across the hood (a bent tube, curved along and across), an
    // emblem on the hood's nose and the left wing mirror's cap, all convex.
    const int chrome = b.mirror(std::string(kTrimChromeName), glm::vec3(0.65f, 0.66f, 0.68f));
    b.mesh(makeTorusArc(3.0f, 0.03f, 30.0f, 192, 24), "trim-strip", chrome, at({0.0f, 0.875f, -1.75f - 3.0f}));
    b.mesh(makeUvSphere(1.0f, 64, 32), "emblem", chrome,
           makeTransform({.translation = {0.0f, 0.86f, -2.35f}, .scale = {0.07f, 0.035f, 0.09f}}));
    b.mesh(makeUvSphere(1.0f, 64, 32), "mirror-cap", chrome,
           makeTransform({.translation = {-0.97f, 0.98f, -0.85f}, .scale = {0.09f, 0.07f, 0.11f}}));
    b.mesh(makeBox({0.2f, 0.3f, 0.3f}), "building", b.colored("building", kWhite), at({-6.0f, 0.3f, -9.0f}, 20.0f));

    Scene& s = b.scene();
    s.camera = {.position = kTrimEye, .target = kTrimLook, .fovYDegrees = kTrimFovDegrees};
    // A streetlight ahead and to the left, for glare from lamps (it does not shade the scene).
    s.lamps.push_back({.name = "streetlight", .position = {-3.0f, 6.0f, -6.0f}, .intensity = 15000.0f});
    s.light = {.direction = glm::normalize(glm::vec3(-0.3f, -1.0f, -0.5f)), .color = glm::vec3(1.0f)};
    s.ambient = glm::vec3(0.25f);
    return b.take();
}

glm::mat4 orbiterWorldFromObject(float seconds) {
    // fmod keeps the angle small for long runs, where seconds * 2 pi would lose float precision.
    const double turns = std::fmod(double(seconds) / double(kOrbitPeriodSeconds), 1.0);
    const double angle = 2.0 * std::numbers::pi * turns;
    const glm::vec3 offset(float(kOrbitRadius * std::cos(angle)), 0.0f, float(-kOrbitRadius * std::sin(angle)));
    // Counter-clockwise seen from above (+Y) is a positive yaw; yawing the box by the orbit
    // angle keeps the same face turned to the sphere.
    return at(kOrbitSphereCenter + offset, float(glm::degrees(angle)));
}

void setOrbitTime(Scene& scene, float seconds) {
    for (Mesh& mesh : scene.meshes) {
        if (mesh.name == kOrbitMovingName) {
            mesh.worldFromObject = orbiterWorldFromObject(seconds);
            return;
        }
    }
    throw Error(ErrorKind::Usage, "scene '" + scene.name + "' has no mesh '" + std::string(kOrbitMovingName) +
                                      "' to move (setOrbitTime needs the built-in orbit scene)");
}

}  // namespace builtin

const std::vector<BuiltinSceneInfo>& builtinScenes() {
    static const std::vector<BuiltinSceneInfo> scenes = {
        {"sphere-room", "mirror sphere in a closed room with six distinct textured walls (every ray hits)"},
        {"torus", "tilted mirror torus reflecting its own inner side, props on a floor under open sky"},
        {"panel", "large freeform mirror panel curved in two directions, a row of props in front"},
        {"occluders", "mirror ellipsoid fenced in by pillars that hide props from a probe at its centre"},
        {"planar", "flat upright mirror with props in front and a textured wall behind the camera"},
        {"dense", "mirror sphere among about a million triangles of tessellated objects (speed work)"},
        {"orbit", "mirror sphere with a box circling it: the dynamic scene (setOrbitTime moves the box)"},
        {"trim", "chrome trim on a car's hood seen from the driver's eye, under a windscreen frame (cubetrace glare)"},
    };
    return scenes;
}

std::optional<Scene> makeBuiltinScene(std::string_view name) {
    if (name == "sphere-room") return builtin::makeSphereRoomScene();
    if (name == "torus") return builtin::makeTorusScene();
    if (name == "panel") return builtin::makePanelScene();
    if (name == "occluders") return builtin::makeOccludersScene();
    if (name == "planar") return builtin::makePlanarScene();
    if (name == "dense") return builtin::makeDenseScene();
    if (name == "orbit") return builtin::makeOrbitScene();
    if (name == "trim") return builtin::makeTrimScene();
    return std::nullopt;
}

Texture fallbackTexture(std::string name) {
    // Magenta and black in 8 x 8 texel squares: unmistakable, and tiny.
    constexpr int kSize = 64, kCell = 8;
    Texture t{std::move(name), kSize, kSize, std::vector<std::uint8_t>(kSize * kSize * 4)};
    for (int y = 0; y < kSize; ++y) {
        for (int x = 0; x < kSize; ++x) {
            const bool magenta = (x / kCell + y / kCell) % 2 == 0;
            std::uint8_t* texel = &t.rgba[std::size_t(y * kSize + x) * 4];
            texel[0] = magenta ? 255 : 0;
            texel[1] = 0;
            texel[2] = magenta ? 255 : 0;
            texel[3] = 255;
        }
    }
    return t;
}

}  // namespace cubetrace
