// Move-only RAII owners of OpenGL objects, created with direct state access (glCreate*) and
// labelled with glObjectLabel so KHR_debug messages name them. Live objects are counted per
// type, so a soak test can check that nothing leaks.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <string_view>
#include <utility>

#include "gl/gl.h"

namespace cubetrace::gl {

enum class ObjectType { Buffer, Texture, Framebuffer, Program, Shader, Query, VertexArray, Sampler, Count };

/// Number of objects of a type alive now (created by this layer and not yet deleted).
int liveObjectCount(ObjectType type);
/// All live objects of every type.
int liveObjectCount();

namespace detail {
void countObject(ObjectType type, int delta);
void labelObject(GLenum identifier, GLuint id, std::string_view label);
}  // namespace detail

/// Owns one GL name. Traits supply create/destroy and the glObjectLabel identifier.
template <typename Traits>
class Object {
public:
    Object() = default;
    explicit Object(std::string_view label) : id_(Traits::create()) {
        detail::countObject(Traits::type, +1);
        detail::labelObject(Traits::labelIdentifier, id_, label);
    }
    template <typename Arg>
    Object(std::string_view label, Arg arg) : id_(Traits::create(arg)) {
        detail::countObject(Traits::type, +1);
        detail::labelObject(Traits::labelIdentifier, id_, label);
    }
    ~Object() { reset(); }
    /// Takes ownership of a name made elsewhere (texture views), labelling it once it is usable.
    static Object adopt(GLuint id, std::string_view label) {
        Object o;
        o.id_ = id;
        detail::countObject(Traits::type, +1);
        detail::labelObject(Traits::labelIdentifier, id, label);
        return o;
    }
    Object(Object&& other) noexcept : id_(std::exchange(other.id_, 0)) {}
    Object& operator=(Object&& other) noexcept {
        if (this != &other) {
            reset();
            id_ = std::exchange(other.id_, 0);
        }
        return *this;
    }
    Object(const Object&) = delete;
    Object& operator=(const Object&) = delete;

    GLuint id() const { return id_; }
    explicit operator bool() const { return id_ != 0; }
    void reset() {
        if (id_ != 0) {
            Traits::destroy(id_);
            detail::countObject(Traits::type, -1);
            id_ = 0;
        }
    }

private:
    GLuint id_ = 0;
};

namespace traits {
struct Buffer {
    static constexpr ObjectType type = ObjectType::Buffer;
    static constexpr GLenum labelIdentifier = GL_BUFFER;
    static GLuint create() { GLuint id; glCreateBuffers(1, &id); return id; }
    static void destroy(GLuint id) { glDeleteBuffers(1, &id); }
};
struct Texture {
    static constexpr ObjectType type = ObjectType::Texture;
    static constexpr GLenum labelIdentifier = GL_TEXTURE;
    static GLuint create(GLenum target) { GLuint id; glCreateTextures(target, 1, &id); return id; }
    static void destroy(GLuint id) { glDeleteTextures(1, &id); }
};
// A texture name without a target yet, as glTextureView requires (glCreateTextures would
// give it one).
struct TextureName {
    static constexpr ObjectType type = ObjectType::Texture;
    static constexpr GLenum labelIdentifier = GL_TEXTURE;
    static GLuint create() { GLuint id; glGenTextures(1, &id); return id; }
    static void destroy(GLuint id) { glDeleteTextures(1, &id); }
};
struct Framebuffer {
    static constexpr ObjectType type = ObjectType::Framebuffer;
    static constexpr GLenum labelIdentifier = GL_FRAMEBUFFER;
    static GLuint create() { GLuint id; glCreateFramebuffers(1, &id); return id; }
    static void destroy(GLuint id) { glDeleteFramebuffers(1, &id); }
};
struct Program {
    static constexpr ObjectType type = ObjectType::Program;
    static constexpr GLenum labelIdentifier = GL_PROGRAM;
    static GLuint create() { return glCreateProgram(); }
    static void destroy(GLuint id) { glDeleteProgram(id); }
};
struct Shader {
    static constexpr ObjectType type = ObjectType::Shader;
    static constexpr GLenum labelIdentifier = GL_SHADER;
    static GLuint create(GLenum stage) { return glCreateShader(stage); }
    static void destroy(GLuint id) { glDeleteShader(id); }
};
struct Query {
    static constexpr ObjectType type = ObjectType::Query;
    static constexpr GLenum labelIdentifier = GL_QUERY;
    static GLuint create(GLenum target) { GLuint id; glCreateQueries(target, 1, &id); return id; }
    static void destroy(GLuint id) { glDeleteQueries(1, &id); }
};
struct VertexArray {
    static constexpr ObjectType type = ObjectType::VertexArray;
    static constexpr GLenum labelIdentifier = GL_VERTEX_ARRAY;
    static GLuint create() { GLuint id; glCreateVertexArrays(1, &id); return id; }
    static void destroy(GLuint id) { glDeleteVertexArrays(1, &id); }
};
struct Sampler {
    static constexpr ObjectType type = ObjectType::Sampler;
    static constexpr GLenum labelIdentifier = GL_SAMPLER;
    static GLuint create() { GLuint id; glCreateSamplers(1, &id); return id; }
    static void destroy(GLuint id) { glDeleteSamplers(1, &id); }
};
}  // namespace traits

using Framebuffer = Object<traits::Framebuffer>;
using Program = Object<traits::Program>;
using Shader = Object<traits::Shader>;
using Query = Object<traits::Query>;
using VertexArray = Object<traits::VertexArray>;
using Sampler = Object<traits::Sampler>;

/// A buffer with immutable storage (glNamedBufferStorage).
class Buffer {
public:
    Buffer() = default;
    Buffer(std::string_view label, std::size_t bytes, const void* data = nullptr,
           GLbitfield flags = GL_DYNAMIC_STORAGE_BIT);
    GLuint id() const { return object_.id(); }
    std::size_t size() const { return size_; }
    void upload(const void* data, std::size_t bytes, std::size_t offset = 0);
    void download(void* data, std::size_t bytes, std::size_t offset = 0) const;

private:
    Object<traits::Buffer> object_;
    std::size_t size_ = 0;
};

struct TextureDesc {
    GLenum target = GL_TEXTURE_2D;  ///< GL_TEXTURE_2D or GL_TEXTURE_CUBE_MAP_ARRAY
    GLenum format = GL_RGBA8;       ///< sized internal format
    int width = 1;
    int height = 1;
    int layers = 1;  ///< for cube map arrays: layer-faces = 6 * number of cubes
    int levels = 1;
};

/// A texture with immutable storage (glTextureStorage2D/3D).
class Texture {
public:
    Texture() = default;
    Texture(std::string_view label, const TextureDesc& desc);
    /// A view of level 0 of `source` under another target (glTextureView), e.g. a cube map array
    /// seen as a 2D array so that shaders can texelFetch face texels: all layers, or `count`
    /// layers from `first` (a layered framebuffer attachment for one slice of the array).
    static Texture view(std::string_view label, const Texture& source, GLenum target, int first = 0, int count = -1);
    GLuint id() const { return view_ ? view_.id() : object_.id(); }
    const TextureDesc& desc() const { return desc_; }
    explicit operator bool() const { return bool(object_) || bool(view_); }

private:
    Object<traits::Texture> object_;
    Object<traits::TextureName> view_;
    TextureDesc desc_;
};

/// Full mip chain length for a size.
int mipLevels(int width, int height);

}  // namespace cubetrace::gl
