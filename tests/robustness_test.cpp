// Hostile inputs without GL: scene files that ask for absurd sizes, nest without end, name
// devices and FIFOs instead of files, or once crashed a fuzzer (tests/data/regress/); and the
// command line's numeric lists at their limits. Each must end in a clear Error (or a fallback
// with a warning), never a crash, a hang or a huge allocation.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cubetrace/error.h>
#include <cubetrace/image_io.h>
#include <cubetrace/scene.h>

#include "args.h"
#include "scene/loader_util.h"
#include "testsupport/fuzz_seed.h"
#include "testsupport/temp_dir.h"

namespace cubetrace {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::TempDir;

#define EXPECT_CONTAINS(haystack, needle) \
    EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "in: " << (haystack)

/// Small files also seed the loader fuzzers; big ones would only slow them down.
void writeFile(const fs::path& path, const std::string& bytes) {
    {
        std::ofstream out(path, std::ios::binary);
        out << bytes;
        ASSERT_TRUE(out.good()) << path;
    }
    if (bytes.size() <= 16384) test::saveFuzzSeed(path);
}

std::string slurp(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

/// Runs `load` and returns the message of the Error(Input) it must throw.
std::string inputError(const std::function<void()>& load) {
    try {
        load();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Input) << e.what();
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "expected cubetrace::Error, got " << e.what();
        return {};
    }
    ADD_FAILURE() << "loaded, expected Error(Input)";
    return {};
}

/// Runs `load` while a watchdog thread keeps opening the write end of `fifo` without
/// blocking: that succeeds only while somebody has the read end open, i.e. a loader that opened
/// the FIFO and would wait there forever. The watchdog then closes its end, which gives the
/// reader end-of-file, so the test cannot hang; the return value says whether it had to.
bool loadOpenedFifo(const fs::path& fifo, const std::function<void()>& load) {
    std::atomic<bool> done{false}, opened{false};
    std::thread watchdog([&] {
        while (!done) {
            const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
            if (fd >= 0) {
                opened = true;
                ::close(fd);
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
    });
    try {
        load();
    } catch (...) {
        done = true;
        watchdog.join();
        throw;
    }
    done = true;
    watchdog.join();
    return opened;
}

fs::path makeFifo(const TempDir& dir, const std::string& name) {
    const fs::path path = dir / name;
    EXPECT_EQ(::mkfifo(path.c_str(), 0600), 0) << path;
    return path;
}

/// A file of `size` bytes that takes no disk space (a hole): enough to test size limits.
fs::path makeSparseFile(const fs::path& path, std::uintmax_t size) {
    std::ofstream(path, std::ios::binary).put('x');
    fs::resize_file(path, size);
    return path;
}

// ---- a minimal valid glTF: one triangle, its buffer embedded as base64 --------------------

std::string base64(const std::string& bytes) {
    static const char* const kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (std::size_t i = 0; i < bytes.size(); i += 3) {
        const std::uint32_t b0 = std::uint8_t(bytes[i]);
        const std::uint32_t b1 = i + 1 < bytes.size() ? std::uint8_t(bytes[i + 1]) : 0;
        const std::uint32_t b2 = i + 2 < bytes.size() ? std::uint8_t(bytes[i + 2]) : 0;
        const std::uint32_t triple = (b0 << 16) | (b1 << 8) | b2;
        out += kAlphabet[(triple >> 18) & 63];
        out += kAlphabet[(triple >> 12) & 63];
        out += i + 1 < bytes.size() ? kAlphabet[(triple >> 6) & 63] : '=';
        out += i + 2 < bytes.size() ? kAlphabet[triple & 63] : '=';
    }
    return out;
}

json triangleGltf() {
    const float positions[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    std::string bin(sizeof positions, '\0');
    std::memcpy(bin.data(), positions, sizeof positions);
    return json{
        {"asset", {{"version", "2.0"}}},
        {"scene", 0},
        {"scenes", json::array({{{"nodes", {0}}}})},
        {"nodes", json::array({{{"name", "tri"}, {"mesh", 0}}})},
        {"meshes", json::array({{{"name", "tri"}, {"primitives", json::array({{{"attributes", {{"POSITION", 0}}}}})}}})},
        {"buffers", json::array({{{"byteLength", bin.size()},
                                  {"uri", "data:application/octet-stream;base64," + base64(bin)}}})},
        {"bufferViews", json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", bin.size()}}})},
        {"accessors", json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}}})},
    };
}

fs::path writeGltf(const TempDir& dir, const json& doc, const std::string& name = "scene.gltf") {
    writeFile(dir / name, doc.dump());
    return dir / name;
}

/// A GLB container holding `jsonText` and no BIN chunk (the glTF spec's layout, 4-byte padded).
std::string glbWithJson(std::string jsonText) {
    while (jsonText.size() % 4 != 0) jsonText += ' ';
    std::string out;
    const auto u32 = [&](std::uint32_t v) {
        for (int i = 0; i < 4; ++i) out += char(std::uint8_t(v >> (8 * i)));
    };
    u32(0x46546C67);  // "glTF"
    u32(2);
    u32(std::uint32_t(12 + 8 + jsonText.size()));
    u32(std::uint32_t(jsonText.size()));
    u32(0x4E4F534A);  // "JSON"
    return out + jsonText;
}

std::string nested(int depth) { return std::string(std::size_t(depth), '[') + std::string(std::size_t(depth), ']'); }

// ---- regression inputs ------------------------------------------------------------------------

/// Every file in tests/data/regress/<kind>/ (README files aside).
std::vector<fs::path> regressionInputs(const char* kind) {
    std::vector<fs::path> out;
    std::error_code ec;
    for (const fs::directory_entry& e : fs::directory_iterator(fs::path(CUBETRACE_REGRESS_DIR) / kind, ec))
        if (e.is_regular_file() && e.path().filename() != "README.md") out.push_back(e.path());
    std::sort(out.begin(), out.end());
    return out;
}

/// A regression input must load, or fail with cubetrace::Error; it ran as a fuzzer input, so it
/// goes through the same entry point as the fuzzer (fuzz/*_fuzzer.cpp).
template <typename F>
void loadsOrFailsCleanly(const fs::path& input, F&& load) {
    SCOPED_TRACE(input.string());
    try {
        load();
    } catch (const Error&) {
        // fine: a clear error
    } catch (const std::exception& e) {
        ADD_FAILURE() << input << ": " << e.what() << " (expected success or cubetrace::Error)";
    }
}

TEST(RegressionInputsTest, GltfInputsLoadOrFailCleanly) {
    for (const fs::path& input : regressionInputs("gltf")) {
        const std::string bytes = slurp(input);
        loadsOrFailsCleanly(input, [&] {
            const bool binary = bytes.rfind("glTF", 0) == 0;
            const std::span<const std::uint8_t> span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
            validateScene(loader::parseGltf(span, binary, "/nonexistent/cubetrace-fuzz/input.gltf"));
        });
    }
}

TEST(RegressionInputsTest, ObjInputsLoadOrFailCleanly) {
    for (const fs::path& input : regressionInputs("obj")) {
        const std::string bytes = slurp(input);
        loadsOrFailsCleanly(input, [&] {
            const std::size_t split = bytes.find('\0');
            std::istringstream obj(bytes.substr(0, split));
            const std::string mtl = split == std::string::npos ? std::string() : bytes.substr(split + 1);
            const loader::MtlSource source = [&](const std::string&, std::string& why) -> std::unique_ptr<std::istream> {
                if (split == std::string::npos) {
                    why = "none";
                    return nullptr;
                }
                return std::make_unique<std::istringstream>(mtl);
            };
            validateScene(loader::parseObj(obj, source, "/nonexistent/cubetrace-fuzz/input.obj"));
        });
    }
}

TEST(RegressionInputsTest, CliArgsInputsParseOrFailCleanly) {
    for (const fs::path& input : regressionInputs("cli_args")) {
        const std::string text = slurp(input);
        loadsOrFailsCleanly(input, [&] { (void)cli::parseSize(text, "--size", 8192); });
        loadsOrFailsCleanly(input, [&] { (void)cli::parseVec3(text, "--camera-pos"); });
        loadsOrFailsCleanly(input, [&] {
            const std::vector<glm::vec3> points = cli::parseVec3List(text, "--probes");
            EXPECT_LE(points.size(), 1024u);
        });
    }
}

// ---- glTF ---------------------------------------------------------------------------------------

TEST(HostileGltfTest, TheMinimalTriangleLoads) {
    TempDir dir;
    const Scene scene = loadGltf(writeGltf(dir, triangleGltf()));
    ASSERT_EQ(scene.meshes.size(), 1u);
    EXPECT_EQ(scene.meshes[0].positions.size(), 3u);
}

TEST(HostileGltfTest, DeeplyNestedJsonIsRefusedBeforeParsing) {
    // 100 000 levels: tinygltf and its JSON library recurse per level and overflowed the stack
    // (a segfault) from about 20 000 levels on, before the nesting check.
    TempDir dir;
    json doc = triangleGltf();
    std::string text = doc.dump();
    text.insert(text.size() - 1, ",\"extras\":" + nested(100000));
    writeFile(dir / "deep.gltf", text);
    EXPECT_CONTAINS(inputError([&] { loadGltf(dir / "deep.gltf"); }), "nested deeper than 512");
    writeFile(dir / "deep.glb", glbWithJson(text));
    EXPECT_CONTAINS(inputError([&] { loadGltf(dir / "deep.glb"); }), "nested deeper than 512");
}

TEST(HostileGltfTest, NestingWithinTheLimitAndBracketsInStringsAreFine) {
    TempDir dir;
    json doc = triangleGltf();
    doc["nodes"][0]["extras"] = json::parse(nested(200));
    doc["nodes"][0]["name"] = std::string(5000, '[');  // in a string: not nesting
    EXPECT_NO_THROW(loadGltf(writeGltf(dir, doc)));
}

TEST(HostileGltfTest, MeshPlacedByManyNodesIsRefusedBeforeReadingIt) {
    // The accessor claims a million vertices over a 36-byte buffer, and 101 nodes place the mesh:
    // 101 * 2e6 elements exceed kMaxSceneElements. The size check runs before any primitive is
    // read, so it is the message, not the accessor's overrun.
    TempDir dir;
    json doc = triangleGltf();
    doc["accessors"][0]["count"] = 1'000'000;
    json roots = json::array();
    for (int i = 0; i < 101; ++i) {
        doc["nodes"][std::size_t(i)] = {{"name", "copy" + std::to_string(i)}, {"mesh", 0}};
        roots.push_back(i);
    }
    doc["scenes"][0]["nodes"] = roots;
    const std::string message = inputError([&] { loadGltf(writeGltf(dir, doc)); });
    EXPECT_CONTAINS(message, "100000000 vertices and indices");
    EXPECT_CONTAINS(message, "once for every node");
}

TEST(HostileGltfTest, BufferUriNamingADeviceIsInputError) {
    TempDir dir;
    json doc = triangleGltf();
    doc["buffers"][0]["uri"] = "/dev/zero";  // endless: read to the end it would exhaust memory
    EXPECT_CONTAINS(inputError([&] { loadGltf(writeGltf(dir, doc)); }), "/dev/zero");
}

TEST(HostileGltfTest, BufferUriNamingAFifoDoesNotBlock) {
    TempDir dir;
    const fs::path fifo = makeFifo(dir, "buffer.bin");
    json doc = triangleGltf();
    doc["buffers"][0]["uri"] = "buffer.bin";
    const fs::path path = writeGltf(dir, doc);
    EXPECT_FALSE(loadOpenedFifo(fifo, [&] { inputError([&] { loadGltf(path); }); })) << "the loader opened a FIFO";
}

TEST(HostileGltfTest, ImageUriNamingAFifoOrAFolderFallsBack) {
    TempDir dir;
    const fs::path fifo = makeFifo(dir, "fifo.png");
    fs::create_directory(dir / "folder.png");
    json doc = triangleGltf();
    doc["images"] = json::array({{{"uri", "fifo.png"}}, {{"uri", "folder.png"}}});
    doc["textures"] = json::array({{{"source", 0}}, {{"source", 1}}});
    doc["materials"] = json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}},
                                    {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 1}}}}}}});
    doc["meshes"][0]["primitives"][0]["material"] = 0;
    doc["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", 0}}}, {"material", 1}});
    const fs::path path = writeGltf(dir, doc);
    Scene scene;
    ::testing::internal::CaptureStderr();
    EXPECT_FALSE(loadOpenedFifo(fifo, [&] { scene = loadGltf(path); })) << "the loader opened a FIFO";
    const std::string log = ::testing::internal::GetCapturedStderr();
    ASSERT_EQ(scene.textures.size(), 2u);
    for (const Texture& t : scene.textures) EXPECT_EQ(t.rgba, fallbackTexture(t.name).rgba) << t.name;
    EXPECT_CONTAINS(log, "fifo.png");
    EXPECT_CONTAINS(log, "folder.png");
}

TEST(HostileGltfTest, UriIsNotShellExpanded) {
    // Old tinygltf passed uris through wordexp(), which runs $(...) (CVE-2022-3008).
    TempDir dir;
    json doc = triangleGltf();
    doc["buffers"][0]["uri"] = "$(touch " + (dir / "expanded").string() + ").bin";
    inputError([&] { loadGltf(writeGltf(dir, doc)); });
    EXPECT_FALSE(fs::exists(dir / "expanded"));
}

TEST(HostileGltfTest, HugeTextureHeaderFallsBackWithoutDecoding) {
    // A 1x1 PNG whose header claims 100000 x 100000 (40 GB of RGBA): refused from the header.
    TempDir dir;
    Image one{1, 1, {1, 2, 3, 255}};
    writePng(dir / "huge.png", one);
    std::string png = slurp(dir / "huge.png");
    for (int at : {16, 20})  // IHDR width and height, big-endian
        for (int i = 0; i < 4; ++i) png[std::size_t(at + i)] = char(std::uint8_t(100000u >> (24 - 8 * i)));
    writeFile(dir / "huge.png", png);
    json doc = triangleGltf();
    doc["images"] = json::array({{{"uri", "huge.png"}}});
    doc["textures"] = json::array({{{"source", 0}}});
    doc["materials"] = json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
    doc["meshes"][0]["primitives"][0]["material"] = 0;
    ::testing::internal::CaptureStderr();
    const Scene scene = loadGltf(writeGltf(dir, doc));
    const std::string log = ::testing::internal::GetCapturedStderr();
    ASSERT_EQ(scene.textures.size(), 1u);
    EXPECT_EQ(scene.textures[0].rgba, fallbackTexture("huge.png").rgba);
    EXPECT_CONTAINS(log, "huge.png");
}

TEST(HostileGltfTest, LightIndexBeyondIntIsInputError) {
    TempDir dir;
    json doc = triangleGltf();
    doc["nodes"][0]["extensions"] = {{"KHR_lights_punctual", {{"light", 1e300}}}};
    doc["extensions"] = {{"KHR_lights_punctual", {{"lights", json::array({{{"type", "directional"}}})}}}};
    EXPECT_CONTAINS(inputError([&] { loadGltf(writeGltf(dir, doc)); }), "not an index");
}

TEST(HostileGltfTest, ZeroScaleIsBakedSoNormalsStayFinite) {
    // A node scale with a 0 has no inverse transpose: the renderer's world normals came out
    // NaN and the Embree reference aborted (assertion ray.valid()) on `cubetrace compare`.
    TempDir dir;
    for (const json& scale : {json{1, 1, 0}, json{0, 0, 0}}) {
        json doc = triangleGltf();
        doc["nodes"][0]["scale"] = scale;
        doc["nodes"][0]["translation"] = {1, 2, 3};
        ::testing::internal::CaptureStderr();
        const Scene scene = loadGltf(writeGltf(dir, doc));
        EXPECT_CONTAINS(::testing::internal::GetCapturedStderr(), "flattens");
        ASSERT_EQ(scene.meshes.size(), 1u);
        const Mesh& mesh = scene.meshes[0];
        EXPECT_EQ(mesh.worldFromObject, glm::mat4(1.0f)) << "the transform is baked into the positions";
        EXPECT_EQ(mesh.positions[1], glm::vec3(1.0f + float(scale[0]), 2.0f, 3.0f));
        for (const glm::vec3& n : mesh.normals) EXPECT_NEAR(glm::length(n), 1.0f, 1e-6f) << scale;
    }
}

TEST(HostileGltfTest, SceneFileThatIsNoRegularFileIsInputError) {
    TempDir dir;
    fs::create_directory(dir / "folder.gltf");
    EXPECT_CONTAINS(inputError([&] { loadGltf(dir / "folder.gltf"); }), "not a regular file");
    const fs::path fifo = makeFifo(dir, "fifo.glb");
    EXPECT_FALSE(loadOpenedFifo(fifo, [&] { inputError([&] { loadGltf(fifo); }); }));
}

TEST(HostileGltfTest, FileOverTheSizeLimitIsRefusedBeforeReading) {
    TempDir dir;
    const fs::path path = makeSparseFile(dir / "big.glb", loader::kMaxFileBytes + 1);
    EXPECT_CONTAINS(inputError([&] { loadGltf(path); }), "more than the limit");
}

// ---- OBJ ----------------------------------------------------------------------------------------

const char* const kTriangleObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n";

TEST(HostileObjTest, MtllibNamingADeviceOrAFifoIsSkippedWithAWarning) {
    TempDir dir;
    const fs::path fifo = makeFifo(dir, "fifo.mtl");
    writeFile(dir / "scene.obj", std::string("mtllib fifo.mtl\nmtllib /dev/zero\n") + kTriangleObj);
    Scene scene;
    ::testing::internal::CaptureStderr();
    EXPECT_FALSE(loadOpenedFifo(fifo, [&] { scene = loadObj(dir / "scene.obj"); })) << "the loader opened a FIFO";
    const std::string log = ::testing::internal::GetCapturedStderr();
    EXPECT_CONTAINS(log, "fifo.mtl");
    EXPECT_CONTAINS(log, "/dev/zero");
    ASSERT_EQ(scene.meshes.size(), 1u);
    EXPECT_EQ(scene.materials.at(std::size_t(scene.meshes[0].material)).name, "default");
}

TEST(HostileObjTest, TextureNamingAFifoOrADeviceFallsBack) {
    TempDir dir;
    const fs::path fifo = makeFifo(dir, "fifo.png");
    writeFile(dir / "scene.mtl", "newmtl red\nKd 1 0 0\nmap_Kd fifo.png\nnewmtl blue\nKd 0 0 1\nmap_Kd /dev/zero\n");
    writeFile(dir / "scene.obj", std::string("mtllib scene.mtl\n") + kTriangleObj + "usemtl blue\nf 1 3 2\n");
    Scene scene;
    ::testing::internal::CaptureStderr();
    EXPECT_FALSE(loadOpenedFifo(fifo, [&] { scene = loadObj(dir / "scene.obj"); })) << "the loader opened a FIFO";
    const std::string log = ::testing::internal::GetCapturedStderr();
    ASSERT_EQ(scene.textures.size(), 2u);
    for (const Texture& t : scene.textures) EXPECT_EQ(t.rgba, fallbackTexture(t.name).rgba) << t.name;
    EXPECT_CONTAINS(log, "not a regular file");
}

TEST(HostileObjTest, SceneFileThatIsNoRegularFileIsInputError) {
    TempDir dir;
    fs::create_directory(dir / "folder.obj");
    EXPECT_CONTAINS(inputError([&] { loadObj(dir / "folder.obj"); }), "not a regular file");
    const fs::path fifo = makeFifo(dir, "fifo.obj");
    EXPECT_FALSE(loadOpenedFifo(fifo, [&] { inputError([&] { loadObj(fifo); }); }));
}

TEST(HostileObjTest, FileOverTheSizeLimitIsRefusedBeforeReading) {
    TempDir dir;
    const fs::path path = makeSparseFile(dir / "big.obj", loader::kMaxFileBytes + 1);
    EXPECT_CONTAINS(inputError([&] { loadObj(path); }), "exceed the limit");
}

TEST(HostileObjTest, PolygonWithManyCornersIsTriangulated) {
    // One face of 10 000 corners on a zig-zag circle (not convex): tinyobj's ear clipping must
    // finish (it is linear per ear here) and give n - 2 triangles.
    TempDir dir;
    std::ostringstream obj;
    const int n = 10000;
    for (int i = 0; i < n; ++i) {
        const double r = i % 2 == 0 ? 1.0 : 1.5, a = 6.283185307179586 * i / n;
        obj << "v " << r * std::cos(a) << " " << r * std::sin(a) << " 0\n";
    }
    obj << "f";
    for (int i = 0; i < n; ++i) obj << " " << i + 1;
    obj << "\n";
    writeFile(dir / "polygon.obj", obj.str());
    const Scene scene = loadObj(dir / "polygon.obj");
    ASSERT_EQ(scene.meshes.size(), 1u);
    EXPECT_EQ(scene.meshes[0].triangleCount(), std::size_t(n - 2));
}

// ---- command-line numbers ------------------------------------------------------------------------

std::string points(int n) {
    std::string s;
    for (int i = 0; i < n; ++i) {
        // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on `"literal" + std::string`.
        if (i > 0) s += ';';
        s += std::to_string(i);
        s += ",0,0";
    }
    return s;
}

TEST(HostileCliArgsTest, ProbeListIsCappedAt1024Points) {
    EXPECT_EQ(cli::parseVec3List(points(1024), "--probes").size(), 1024u);
    // The 1025th point used to be accepted: the count was checked after adding it.
    EXPECT_THROW(cli::parseVec3List(points(1025), "--probes"), Error);
}

TEST(HostileCliArgsTest, ExtremeNumbersAreRefusedOrKept) {
    EXPECT_EQ(cli::parseVec3("3e38,-3e38,1e-30", "--camera-pos").x, 3e38f);
    using namespace std::string_view_literals;
    for (std::string_view bad : {"4e38,0,0"sv, "0x10,0,0"sv, "1,2,3\n"sv, "1;2;3"sv, "1,2\0,3"sv, "１,2,3"sv})
        EXPECT_THROW(cli::parseVec3(bad, "--camera-pos"), Error) << bad;
    for (const char* bad : {"99999999999999999999x1", "1x-0", "0x0", " x ", "8192x8193"})
        EXPECT_THROW(cli::parseSize(bad, "--size", 8192), Error) << bad;
}

// ---- output files --------------------------------------------------------------------------------

TEST(OutputSafetyTest, FailedRenameLeavesNoTemporaryFile) {
    // The final name is a non-empty folder: the temporary file is written, the rename fails,
    // and the temporary file is removed again.
    TempDir dir;
    fs::create_directories(dir / "result.json" / "inside");
    EXPECT_THROW(writeFileAtomic(dir / "result.json", "{}"), Error);
    int entries = 0;
    for ([[maybe_unused]] const fs::directory_entry& e : fs::directory_iterator(dir.path())) ++entries;
    EXPECT_EQ(entries, 1) << "a temporary file was left behind";
}

TEST(OutputSafetyTest, UnwritableFolderIsInputError) {
    TempDir dir;
    std::ofstream(dir / "plain-file") << "x";
    try {
        checkWritable(dir / "plain-file" / "image.png");
        ADD_FAILURE() << "checkWritable accepted a path below a regular file";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Input);
        EXPECT_CONTAINS(e.what(), "plain-file");
    }
}

}  // namespace
}  // namespace cubetrace
