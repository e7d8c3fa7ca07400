// Writing results: PNG images and text files, atomically (a temporary file renamed into
// place), so an interrupted run never leaves a truncated file under the final name.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include <cubetrace/renderer.h>

namespace cubetrace {

/// Throws Error(Input) when a file cannot be created at path (missing or read-only folder).
/// Meant to run before an expensive render.
void checkWritable(const std::filesystem::path& path);

void writeFileAtomic(const std::filesystem::path& path, std::string_view contents);

void writePng(const std::filesystem::path& path, const Image& image);

/// The PNG file bytes of an image (for inlining into a report as a data: URL).
std::string encodePng(const Image& image);

/// Reads a PNG (or any format stb_image reads) as 8-bit RGBA; throws Error(Input).
Image readImage(const std::filesystem::path& path);

}  // namespace cubetrace
