// Scene helpers: validation, bounds, winding numbers, mirror names, loading by name.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <cubetrace/error.h>
#include <cubetrace/scene.h>

#include "scene/mesh_builder.h"

namespace cubetrace {
namespace {

Scene oneTriangle() {
    Scene s;
    s.name = "tri";
    s.materials.push_back({});
    Mesh m;
    m.name = "tri";
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    m.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
    m.uvs = {{0, 0}, {1, 0}, {0, 1}};
    m.indices = {0, 1, 2};
    s.meshes.push_back(m);
    return s;
}

ErrorKind kindOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.kind();
    }
    return ErrorKind::Internal;
}

TEST(Scene, ValidateAcceptsGoodScene) { EXPECT_NO_THROW(validateScene(oneTriangle())); }

TEST(Scene, ValidateRejectsNonFiniteNamingTheMesh) {
    Scene s = oneTriangle();
    s.meshes[0].positions[1].y = std::numeric_limits<float>::quiet_NaN();
    try {
        validateScene(s);
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Input);
        EXPECT_NE(std::string(e.what()).find("mesh 'tri'"), std::string::npos) << e.what();
    }
}

TEST(Scene, ValidateRejectsBadIndicesAndMaterials) {
    Scene s = oneTriangle();
    s.meshes[0].indices[2] = 3;
    EXPECT_EQ(kindOf([&] { validateScene(s); }), ErrorKind::Input);
    s = oneTriangle();
    s.meshes[0].material = 4;
    EXPECT_EQ(kindOf([&] { validateScene(s); }), ErrorKind::Input);
    s = oneTriangle();
    s.camera.target = s.camera.position;
    EXPECT_EQ(kindOf([&] { validateScene(s); }), ErrorKind::Input);
}

TEST(Scene, WindingNumberInsideAndOutsideSphere) {
    Mesh sphere = makeUvSphere(1.0f, 32, 16);
    EXPECT_NEAR(windingNumber(sphere, {0.1f, 0.2f, -0.3f}), 1.0f, 1e-3f);
    EXPECT_NEAR(windingNumber(sphere, {2.0f, 0.0f, 0.0f}), 0.0f, 1e-3f);
    sphere.worldFromObject[3] = glm::vec4(5.0f, 0.0f, 0.0f, 1.0f);  // moved: the origin is now outside
    EXPECT_NEAR(windingNumber(sphere, {0.0f, 0.0f, 0.0f}), 0.0f, 1e-3f);
    EXPECT_NEAR(windingNumber(sphere, {5.0f, 0.5f, 0.0f}), 1.0f, 1e-3f);
}

TEST(Scene, MirrorNamesMatchMeshesOrMaterials) {
    Scene s = oneTriangle();
    s.materials[0].name = "paint";
    applyMirrorNames(s, {"tri"});
    EXPECT_TRUE(s.isMirror(s.meshes[0]));
    Scene t = oneTriangle();
    t.materials[0].name = "paint";
    applyMirrorNames(t, {"paint"});
    EXPECT_TRUE(t.isMirror(t.meshes[0]));
    EXPECT_EQ(kindOf([&] { applyMirrorNames(t, {"nothing"}); }), ErrorKind::Usage);
}

TEST(Scene, LoadSceneRejectsUnknownNamesListingBuiltins) {
    try {
        loadScene("no-such-scene");
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Usage);
        EXPECT_NE(std::string(e.what()).find("sphere-room"), std::string::npos) << e.what();
    }
    EXPECT_EQ(kindOf([] { loadScene("/nonexistent/file.gltf"); }), ErrorKind::Input);
    EXPECT_EQ(kindOf([] { loadScene("/nonexistent/file.obj"); }), ErrorKind::Input);
}

TEST(Scene, CheckMacroCarriesKindAndMessage) {
    try {
        CT_CHECK_AS(ErrorKind::Input, 1 + 1 == 3) << "value " << 42;
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Input);
        EXPECT_EQ(std::string(e.what()), "value 42");
        EXPECT_EQ(e.exitCode(), 3);
    }
}

}  // namespace
}  // namespace cubetrace
