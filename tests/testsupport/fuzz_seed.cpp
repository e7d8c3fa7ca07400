#include "testsupport/fuzz_seed.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace cubetrace::test {

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& path) {
    // Only regular files: the hostile-input tests put FIFOs and devices beside their scenes,
    // and reading a FIFO with no writer blocks for ever.
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return {};
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string lowerExtension(const fs::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

void save(const fs::path& folder, const std::string& bytes) {
    // FNV-1a, 64 bits: a stable name from the content, so reruns do not pile up copies.
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (unsigned char c : bytes) h = (h ^ c) * 0x100000001b3ull;
    char name[17];
    std::snprintf(name, sizeof name, "%016llx", static_cast<unsigned long long>(h));
    std::error_code ec;
    fs::create_directories(folder, ec);
    std::ofstream(folder / name, std::ios::binary) << bytes;
}

std::string objSeed(const fs::path& obj) {
    std::string seed = slurp(obj);
    std::vector<fs::path> mtls;
    std::error_code ec;
    for (const fs::directory_entry& e : fs::directory_iterator(obj.parent_path(), ec))
        if (lowerExtension(e.path()) == ".mtl") mtls.push_back(e.path());
    std::sort(mtls.begin(), mtls.end());
    if (!mtls.empty()) seed += '\0';
    for (const fs::path& mtl : mtls) seed += slurp(mtl);
    return seed;
}

}  // namespace

void saveFuzzSeed(const fs::path& written) {
    const char* dir = std::getenv("CUBETRACE_FUZZ_SEED_DIR");
    if (dir == nullptr || *dir == '\0') return;
    const fs::path seeds(dir);
    const std::string ext = lowerExtension(written);
    if (ext == ".gltf" || ext == ".glb") {
        save(seeds / "gltf", slurp(written));
    } else if (ext == ".obj") {
        save(seeds / "obj", objSeed(written));
    } else if (ext == ".mtl") {
        std::error_code ec;
        for (const fs::directory_entry& e : fs::directory_iterator(written.parent_path(), ec))
            if (lowerExtension(e.path()) == ".obj") save(seeds / "obj", objSeed(e.path()));
    }
}

}  // namespace cubetrace::test
