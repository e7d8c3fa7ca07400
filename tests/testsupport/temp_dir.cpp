#include "testsupport/temp_dir.h"

#include <cstdlib>
#include <string>

namespace cubetrace::test {

TempDir::TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "cubetrace-test-XXXXXX").string();
    if (char* p = ::mkdtemp(pattern.data())) path_ = p;
}

TempDir::~TempDir() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
}

}  // namespace cubetrace::test
