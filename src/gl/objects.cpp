#include "gl/objects.h"

#include <algorithm>
#include <bit>

#include <cubetrace/error.h>

#include "gl/formats.h"

namespace cubetrace::gl {

namespace {
std::array<std::atomic<int>, std::size_t(ObjectType::Count)> gLiveObjects{};
}

int liveObjectCount(ObjectType type) { return gLiveObjects[std::size_t(type)].load(); }

int liveObjectCount() {
    int n = 0;
    for (const auto& c : gLiveObjects) n += c.load();
    return n;
}

namespace detail {
void countObject(ObjectType type, int delta) { gLiveObjects[std::size_t(type)] += delta; }

void labelObject(GLenum identifier, GLuint id, std::string_view label) {
    CT_CHECK(id != 0) << "creating GL object '" << label << "' failed";
    if (!label.empty()) glObjectLabel(identifier, id, GLsizei(label.size()), label.data());
}
}  // namespace detail

Buffer::Buffer(std::string_view label, std::size_t bytes, const void* data, GLbitfield flags)
    : object_(label), size_(bytes) {
    // Zero-sized storage is an error in GL; keep one byte so empty scenes still bind something.
    glNamedBufferStorage(object_.id(), GLsizeiptr(std::max<std::size_t>(bytes, 1)), bytes ? data : nullptr, flags);
}

void Buffer::upload(const void* data, std::size_t bytes, std::size_t offset) {
    CT_CHECK(offset + bytes <= size_) << "upload of " << bytes << " bytes at " << offset << " past buffer size " << size_;
    glNamedBufferSubData(id(), GLintptr(offset), GLsizeiptr(bytes), data);
}

void Buffer::download(void* data, std::size_t bytes, std::size_t offset) const {
    CT_CHECK(offset + bytes <= size_) << "download of " << bytes << " bytes at " << offset << " past buffer size " << size_;
    glGetNamedBufferSubData(id(), GLintptr(offset), GLsizeiptr(bytes), data);
}

Texture::Texture(std::string_view label, const TextureDesc& desc) : object_(label, desc.target), desc_(desc) {
    CT_CHECK(desc.width > 0 && desc.height > 0 && desc.layers > 0 && desc.levels > 0) << "bad texture size for " << label;
    switch (desc.target) {
        case GL_TEXTURE_2D:
            glTextureStorage2D(id(), desc.levels, desc.format, desc.width, desc.height);
            break;
        case GL_TEXTURE_CUBE_MAP_ARRAY:
        case GL_TEXTURE_2D_ARRAY:
            CT_CHECK(desc.target != GL_TEXTURE_CUBE_MAP_ARRAY || desc.layers % 6 == 0)
                << label << ": cube map array layers must be a multiple of 6";
            glTextureStorage3D(id(), desc.levels, desc.format, desc.width, desc.height, desc.layers);
            break;
        default:
            CT_CHECK(false) << "unsupported texture target " << desc.target;
    }
    // A driver that cannot allocate the storage (GL_OUT_OF_MEMORY) leaves the texture without
    // any, and it would read as zero everywhere. Asked of the texture, not of the error flag,
    // which may hold the host application's errors.
    GLint immutable = GL_FALSE;
    glGetTextureParameteriv(id(), GL_TEXTURE_IMMUTABLE_FORMAT, &immutable);
    CT_CHECK_AS(ErrorKind::Usage, immutable == GL_TRUE)
        << "the driver could not allocate texture '" << label << "' (" << desc.width << "x" << desc.height << ", " << desc.layers
        << " layers, " << double(texelBytes(desc.format)) * desc.width * desc.height * desc.layers / (1024.0 * 1024.0)
        << " MiB at level 0): use smaller sizes, fewer --layers or fewer probes";
    // GL's default min filter (NEAREST_MIPMAP_LINEAR) makes integer textures incomplete, so
    // they would read as zero; start from nearest filtering and let samplers choose otherwise.
    glTextureParameteri(id(), GL_TEXTURE_MIN_FILTER, desc.levels > 1 ? GL_NEAREST_MIPMAP_NEAREST : GL_NEAREST);
    glTextureParameteri(id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
}

Texture Texture::view(std::string_view label, const Texture& source, GLenum target, int first, int count) {
    if (count < 0) count = source.desc().layers - first;
    CT_CHECK(first >= 0 && count > 0 && first + count <= source.desc().layers)
        << label << ": layers " << first << ".." << first + count << " of " << source.desc().layers;
    Texture t;
    GLuint id = traits::TextureName::create();
    glTextureView(id, target, source.id(), source.desc().format, 0, 1, GLuint(first), GLuint(count));
    t.view_ = Object<traits::TextureName>::adopt(id, label);
    t.desc_ = source.desc();
    t.desc_.target = target;
    t.desc_.levels = 1;
    t.desc_.layers = count;
    glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    return t;
}

int mipLevels(int width, int height) { return std::bit_width(unsigned(std::max(width, height))); }

}  // namespace cubetrace::gl
