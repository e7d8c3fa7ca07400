#include <cubetrace/image_io.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <system_error>

#include <unistd.h>

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

#include <cubetrace/error.h>

namespace cubetrace {

namespace {

std::filesystem::path tempPathFor(const std::filesystem::path& path) {
    // Built by appending: GCC 12 warns falsely (-Wrestrict) on `"." + std::string` at -O3.
    std::string name(1, '.');
    name += path.filename().string();
    name += ".tmp";
    name += std::to_string(::getpid());
    return path.parent_path() / name;
}

}  // namespace

void checkWritable(const std::filesystem::path& path) {
    CT_CHECK_AS(ErrorKind::Input, !path.filename().empty()) << path.string() << ": not a file name";
    const std::filesystem::path tmp = tempPathFor(path);
    {
        std::ofstream probe(tmp, std::ios::binary);
        CT_CHECK_AS(ErrorKind::Input, bool(probe)) << path.string() << ": cannot write here (missing or read-only folder?)";
    }
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
}

void writeFileAtomic(const std::filesystem::path& path, std::string_view contents) {
    const std::filesystem::path tmp = tempPathFor(path);
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        CT_CHECK_AS(ErrorKind::Input, bool(out)) << path.string() << ": cannot write";
        out.write(contents.data(), std::streamsize(contents.size()));
        out.flush();
        CT_CHECK_AS(ErrorKind::Input, bool(out)) << path.string() << ": write failed (disk full?)";
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::filesystem::remove(tmp, ec);
        throw Error(ErrorKind::Input, path.string() + ": cannot rename the finished file into place");
    }
}

std::string encodePng(const Image& image) {
    CT_CHECK(image.width > 0 && image.height > 0 && image.rgba.size() == std::size_t(image.width) * std::size_t(image.height) * 4)
        << "encodePng: inconsistent image " << image.width << "x" << image.height;
    std::string bytes;
    auto append = [](void* context, void* data, int size) {
        static_cast<std::string*>(context)->append(static_cast<const char*>(data), std::size_t(size));
    };
    CT_CHECK(stbi_write_png_to_func(append, &bytes, image.width, image.height, 4, image.rgba.data(), image.width * 4) != 0)
        << "PNG encoding failed for a " << image.width << "x" << image.height << " image";
    return bytes;
}

void writePng(const std::filesystem::path& path, const Image& image) { writeFileAtomic(path, encodePng(image)); }

Image readImage(const std::filesystem::path& path) {
    int w = 0, h = 0, n = 0;
    stbi_uc* data = stbi_load(path.string().c_str(), &w, &h, &n, 4);
    CT_CHECK_AS(ErrorKind::Input, data != nullptr) << path.string() << ": cannot read image (" << stbi_failure_reason() << ")";
    Image img{w, h, std::vector<std::uint8_t>(data, data + std::size_t(w) * std::size_t(h) * 4)};
    stbi_image_free(data);
    return img;
}

}  // namespace cubetrace
