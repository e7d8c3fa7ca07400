// Pieces the glTF and OBJ loaders share: limits, warnings, normals, texture decoding and the
// default camera. Internal to src/scene/; nothing here is public API.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <istream>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <cubetrace/scene.h>

namespace cubetrace::loader {

// Upper bounds checked before anything is allocated, so a corrupt or hostile count in a file
// fails with a message instead of std::bad_alloc (or a 16 GiB allocation that succeeds).
inline constexpr std::size_t kMaxElements = 50'000'000;  ///< vertices or indices per mesh
/// Vertices plus indices of all meshes together. Counted per use, so a small glTF that places
/// one big mesh under thousands of nodes is refused instead of multiplying it in memory
/// (about 32 bytes per vertex on the CPU, as much again on the GPU: some 3 GiB at the limit).
inline constexpr std::size_t kMaxSceneElements = 100'000'000;
inline constexpr int kMaxTextureSide = 16384;            ///< GL_MAX_TEXTURE_SIZE of current GPUs
/// Any one file a scene reads: the scene file itself, a glTF buffer or image, an MTL. GLB
/// lengths are 32-bit anyway, and a bigger OBJ would exceed kMaxSceneElements.
inline constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t(1) << 31;
/// JSON nesting in a glTF document. tinygltf and its JSON library recurse once per level, so
/// about 20 000 levels overflow an 8 MiB stack (a crash found by hand: "extras": [[[[...]]]]);
/// real exporters stay under 10.
inline constexpr int kMaxJsonDepth = 512;

/// The bytes of a regular file of at most kMaxFileBytes. Anything else (missing, a folder, a
/// device or FIFO such as /dev/zero or /dev/stdin, whose reading never ends, or a bigger file)
/// gives nullopt and the reason in `why`; the size is checked before anything is allocated.
std::optional<std::vector<std::uint8_t>> readRegularFile(const std::filesystem::path& file, std::string& why);

/// Throws Error(Input) "<path>: JSON nested deeper than kMaxJsonDepth levels" when arrays and
/// objects nest deeper than that (brackets in strings do not count).
void checkJsonDepth(std::string_view json, const std::filesystem::path& path);

// ---- the loaders on bytes in memory (loadGltf and loadObj read the file and call these; the
// fuzzers in fuzz/ call them directly) ----------------------------------------------------------

/// glTF from memory: GLB when `binary`, else JSON text. External buffers and images are read
/// relative to path's folder, through readRegularFile; errors name `path`.
Scene parseGltf(std::span<const std::uint8_t> bytes, bool binary, const std::filesystem::path& path);

/// Opens an MTL named by an OBJ's mtllib line; nullptr (with the reason in `why`) when there is none.
using MtlSource = std::function<std::unique_ptr<std::istream>(const std::string& name, std::string& why)>;

/// OBJ from a stream; `mtl` supplies the MTL files it names. Textures (map_Kd) are read relative
/// to path's folder; errors name `path`.
Scene parseObj(std::istream& obj, const MtlSource& mtl, const std::filesystem::path& path);

/// Writes "warning: <path>: <message>" to stderr.
void warn(const std::filesystem::path& path, std::string_view message);

/// Lower-case extension with its dot (".glb").
std::string lowerExtension(const std::filesystem::path& path);

/// Whether `text` starts with `lowerPrefix` (lower case) in any case: "Probe.001" and "probe".
bool startsWithAnyCase(std::string_view text, std::string_view lowerPrefix);

/// A parser's multi-line message as one line: lines joined by "; ", blank lines dropped.
std::string oneLine(std::string_view text);

/// The material of faces that name none: opaque mid grey, named "default".
Material defaultMaterial();

/// Replaces every zero-length normal (absent in the file) by the area-weighted smooth normal
/// and normalises the others; first resizes normals to one per position. Vertices with equal
/// weldIds[i] share one smooth normal (OBJ passes its position index, so a uv seam does not
/// show as a shading seam); without weldIds the index topology decides, as in the file.
/// Indices must be in range and positions finite.
void computeSmoothNormals(Mesh& mesh, std::span<const std::uint32_t> weldIds = {});

/// Throws Error(Input) "<path>: mesh '<name>': non-finite ... at vertex i" for NaN or Inf data.
void checkFinite(const Mesh& mesh, const std::filesystem::path& path);

/// Decodes an encoded image (PNG, JPEG, ...) into 8-bit RGBA: stb_image expands 1 to 3
/// channels and reduces 16-bit images to 8 bits. When that fails, or a side exceeds
/// kMaxTextureSide (checked from the header, before decoding), it warns
/// "warning: <path>: texture <name>: <why>; using fallback" and returns fallbackTexture(name).
Texture decodeTexture(std::span<const std::uint8_t> encoded, const std::string& name,
                      const std::filesystem::path& path);

/// Reads an image file and decodes it as decodeTexture does; an unreadable file gives the
/// same warning and the fallback.
Texture loadTextureFile(const std::filesystem::path& file, const std::string& name,
                        const std::filesystem::path& path);

/// The warning and fallback of decodeTexture, for callers that have no bytes to decode.
Texture fallbackWithWarning(const std::string& name, std::string_view why, const std::filesystem::path& path);

/// A camera for a file that defines none: looks at the bounds' centre from the front (+Z) and a
/// little above, along (0, 0.3, 1), from 1.1 times the distance at which the bounding sphere
/// just fits the 45-degree vertical field of view. Empty bounds give the default Camera.
Camera frameBounds(const Bounds& bounds);

}  // namespace cubetrace::loader
