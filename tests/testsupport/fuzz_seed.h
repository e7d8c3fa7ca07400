// Seed corpora for the fuzzers (fuzz/, scripts/fuzz.sh), made by the tests: a test that writes
// a scene file hands it to saveFuzzSeed, which copies it into $CUBETRACE_FUZZ_SEED_DIR when that
// is set, and does nothing otherwise.
#pragma once

#include <filesystem>

namespace cubetrace::test {

/// Copies a scene file just written: .gltf and .glb into <seed dir>/gltf; .obj into
/// <seed dir>/obj, with the .mtl files of its folder appended after a NUL byte (the OBJ
/// fuzzer's input format); an .mtl re-saves the .obj files beside it. Seeds are named by a
/// hash of their bytes, so one written twice is kept once.
void saveFuzzSeed(const std::filesystem::path& written);

}  // namespace cubetrace::test
