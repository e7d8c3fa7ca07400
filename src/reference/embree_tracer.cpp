#include "reference/embree_tracer.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <exception>
#include <mutex>
#include <string>
#include <thread>

#include <embree3/rtcore.h>

#include <cubetrace/error.h>

#include "reference/shading.h"

namespace cubetrace {

namespace {

const char* embreeErrorName(RTCError code) {
    switch (code) {
        case RTC_ERROR_NONE: return "no error";
        case RTC_ERROR_UNKNOWN: return "unknown error";
        case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
        case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
        case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
        case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
        case RTC_ERROR_CANCELLED: return "cancelled";
    }
    return "unrecognised error";
}

// World-space triangles exactly as GpuScene uploads them, plus what shading a hit needs.
struct MeshData {
    std::vector<WorldVertex> vertices;
    std::vector<std::uint32_t> indices;
    int material = 0;
};

}  // namespace

struct ReferenceTracer::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::vector<MeshData> meshes;
    std::vector<Material> materials;
    std::vector<LinearTexture> textures;
    DirectionalLight light;
    glm::vec3 ambient{0.0f};
    SkyColors sky;

    // Embree reports errors per thread through rtcGetDeviceError, so errors raised on worker
    // threads are collected here by the device's error callback instead.
    std::mutex errorMutex;
    std::string errors;

    Impl() = default;
    Impl(const Impl&) = delete;
    Impl& operator=(const Impl&) = delete;
    ~Impl() {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }

    static void onError(void* user, RTCError code, const char* message) {
        auto* self = static_cast<Impl*>(user);
        const std::lock_guard lock(self->errorMutex);
        if (!self->errors.empty()) self->errors += "; ";
        self->errors += std::string(embreeErrorName(code)) + (message ? std::string(": ") + message : std::string());
    }

    // Throws Error(Internal) naming `what` when Embree reported an error since the last check.
    void check(const char* what) {
        std::string message;
        {
            const std::lock_guard lock(errorMutex);
            message.swap(errors);
        }
        const RTCError code = device ? rtcGetDeviceError(device) : RTC_ERROR_NONE;
        if (message.empty() && code != RTC_ERROR_NONE) message = embreeErrorName(code);
        CT_CHECK(message.empty()) << "Embree failed while " << what << ": " << message;
    }
};

ReferenceTracer::ReferenceTracer(const Scene& scene, const SkyColors& sky) : impl_(std::make_unique<Impl>()) {
    Impl& s = *impl_;
    s.materials = scene.materials;
    s.light = scene.light;
    s.ambient = scene.ambient;
    s.sky = sky;
    s.textures.reserve(scene.textures.size());
    for (const Texture& t : scene.textures) s.textures.emplace_back(t);
    for (const Material& m : s.materials)
        CT_CHECK(m.texture < int(s.textures.size()))
            << "material '" << m.name << "' has texture " << m.texture << " of " << s.textures.size();

    s.device = rtcNewDevice(nullptr);
    CT_CHECK(s.device != nullptr) << "Embree could not create a device: " << embreeErrorName(rtcGetDeviceError(nullptr));
    rtcSetDeviceErrorFunction(s.device, &Impl::onError, &s);

    s.scene = rtcNewScene(s.device);
    s.check("creating the scene");
    // Robust traversal: no accuracy-reducing shortcuts, so rays cannot slip through the shared
    // edges of a watertight mesh (a closed room must give 100 % hits).
    rtcSetSceneFlags(s.scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(s.scene, RTC_BUILD_QUALITY_HIGH);

    s.meshes.resize(scene.meshes.size());
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        const Mesh& mesh = scene.meshes[m];
        MeshData& data = s.meshes[m];
        data.vertices = worldVertices(mesh);
        data.indices = mesh.indices;
        data.material = mesh.material;
        CT_CHECK(mesh.material >= 0 && std::size_t(mesh.material) < s.materials.size())
            << "mesh '" << mesh.name << "' has material " << mesh.material << " of " << s.materials.size();
        const std::size_t triangles = mesh.triangleCount();
        if (triangles == 0) continue;  // nothing to hit; the mesh index stays unused

        RTCGeometry geometry = rtcNewGeometry(s.device, RTC_GEOMETRY_TYPE_TRIANGLE);
        s.check("creating a triangle geometry");
        auto* positions = static_cast<float*>(rtcSetNewGeometryBuffer(
            geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), data.vertices.size()));
        auto* indices = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(
            geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(std::uint32_t), triangles));
        s.check("allocating geometry buffers");
        for (std::size_t i = 0; i < data.vertices.size(); ++i)
            std::memcpy(positions + 3 * i, &data.vertices[i].position, 3 * sizeof(float));
        std::memcpy(indices, data.indices.data(), 3 * triangles * sizeof(std::uint32_t));
        rtcCommitGeometry(geometry);
        // The geometry ID is the mesh index, so a hit names its mesh without a lookup table.
        rtcAttachGeometryByID(s.scene, geometry, static_cast<unsigned>(m));
        rtcReleaseGeometry(geometry);
        s.check(("adding mesh '" + mesh.name + "'").c_str());
    }
    rtcCommitScene(s.scene);
    s.check("building the BVH");
}

ReferenceTracer::~ReferenceTracer() = default;
ReferenceTracer::ReferenceTracer(ReferenceTracer&&) noexcept = default;
ReferenceTracer& ReferenceTracer::operator=(ReferenceTracer&&) noexcept = default;

bool ReferenceTracer::intersect(glm::vec3 origin, glm::vec3 direction, SurfaceHit& hit) const {
    const Impl& s = *impl_;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh{};
    rh.ray.org_x = origin.x;
    rh.ray.org_y = origin.y;
    rh.ray.org_z = origin.z;
    // tnear = 0: ray origins are already offset off the surface they leave (rays.h).
    rh.ray.tnear = 0.0f;
    rh.ray.dir_x = direction.x;
    rh.ray.dir_y = direction.y;
    rh.ray.dir_z = direction.z;
    rh.ray.time = 0.0f;
    rh.ray.tfar = std::numeric_limits<float>::infinity();
    rh.ray.mask = ~0u;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(s.scene, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;

    const MeshData& mesh = s.meshes[rh.hit.geomID];
    const std::uint32_t* tri = &mesh.indices[3 * std::size_t(rh.hit.primID)];
    const WorldVertex &a = mesh.vertices[tri[0]], &b = mesh.vertices[tri[1]], &c = mesh.vertices[tri[2]];
    const float u = rh.hit.u, v = rh.hit.v, w = 1.0f - u - v;
    hit.t = rh.ray.tfar;
    // The barycentric blend lies on the triangle itself (to rounding), a better start for the
    // next bounce than origin + t * direction, whose error grows with t.
    hit.position = w * a.position + u * b.position + v * c.position;
    glm::vec3 n = w * a.normal + u * b.normal + v * c.normal;
    // Opposite vertex normals can cancel; the geometric normal is then the only sensible one.
    if (glm::dot(n, n) < 1e-12f) n = glm::vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
    n = glm::normalize(n);
    hit.normal = glm::dot(n, direction) > 0.0f ? -n : n;
    hit.uv = w * a.uv + u * b.uv + v * c.uv;
    hit.mesh = rh.hit.geomID;
    hit.primitive = rh.hit.primID;
    hit.barycentric = {u, v};
    return true;
}

ReferenceHit ReferenceTracer::tracePath(glm::vec3 origin, glm::vec3 direction, int maxBounces,
                                        std::span<ReferenceVertex> path) const {
    CT_CHECK(maxBounces >= 1 && maxBounces <= kMaxReferenceBounces)
        << "maxBounces is " << maxBounces << ", must be in [1, " << kMaxReferenceBounces << "]";
    CT_CHECK(path.empty() || path.size() >= std::size_t(maxBounces))
        << "path holds " << path.size() << " vertices for " << maxBounces << " bounces";
    const Impl& s = *impl_;
    ReferenceHit r;
    glm::vec3 throughput(1.0f);
    glm::vec3 o = origin, d = glm::normalize(direction);
    for (int segment = 0;; ++segment) {
        r.bounces = segment;
        r.origin = o;
        r.direction = d;
        SurfaceHit h;
        if (!intersect(o, d, h)) {
            r.status = TraceStatus::Sky;
            r.position = glm::vec3(std::numeric_limits<float>::infinity());
            r.mesh = r.primitive = kNoMesh;
            r.radiance = throughput * skyRadiance(d, s.sky);
            if (!path.empty()) path[std::size_t(segment)] = {r.position, kNoMesh, TraceStatus::Sky};
            return r;
        }
        r.status = TraceStatus::Hit;
        r.position = h.position;
        r.mesh = h.mesh;
        r.primitive = h.primitive;
        if (!path.empty()) path[std::size_t(segment)] = {h.position, h.mesh, TraceStatus::Hit};
        const Material& material = s.materials[std::size_t(s.meshes[h.mesh].material)];
        if (!material.mirror) {
            const glm::vec4 texel = material.texture >= 0 ? s.textures[std::size_t(material.texture)].sample(h.uv)
                                                          : glm::vec4(1.0f);
            r.radiance = throughput * shadeSurface(materialAlbedo(material, texel), h.normal, s.light, s.ambient);
            return r;
        }
        if (segment + 1 >= maxBounces) {
            r.radiance = glm::vec3(0.0f);  // budget spent on a mirror: black (file comment)
            return r;
        }
        throughput *= material.reflectance;
        o = h.position + rayOffset(h.position) * h.normal;
        d = glm::normalize(glm::reflect(d, h.normal));
    }
}

std::vector<ReferenceHit> ReferenceTracer::trace(std::span<const ReflectionRay> rays,
                                                 const ReferenceTraceOptions& options) const {
    return traceBatch(rays, options, nullptr);
}

std::vector<ReferenceHit> ReferenceTracer::trace(std::span<const ReflectionRay> rays, const ReferenceTraceOptions& options,
                                                 ReferencePaths& paths) const {
    return traceBatch(rays, options, &paths);
}

std::vector<ReferenceHit> ReferenceTracer::traceBatch(std::span<const ReflectionRay> rays,
                                                      const ReferenceTraceOptions& options, ReferencePaths* paths) const {
    CT_CHECK(options.maxBounces >= 1 && options.maxBounces <= kMaxReferenceBounces)
        << "maxBounces is " << options.maxBounces << ", must be in [1, " << kMaxReferenceBounces << "]";
    const std::size_t total = rays.size();
    const auto budget = std::size_t(options.maxBounces);
    std::vector<ReferenceHit> out(total);
    if (paths) {
        paths->maxBounces = options.maxBounces;
        paths->vertices.assign(total * budget, ReferenceVertex{});
    }
    if (total == 0) {
        if (options.progress) options.progress(0, 0);
        return out;
    }

    // Chunks of rays handed out through an atomic counter: cheap, and balances the load when
    // some rays bounce many times and others leave at once.
    constexpr std::size_t kChunk = 256;
    const std::size_t chunks = (total + kChunk - 1) / kChunk;
    const int hardware = int(std::max(1u, std::thread::hardware_concurrency()));
    const int threads = int(std::min<std::size_t>(chunks, std::size_t(options.threads > 0 ? options.threads : hardware)));

    std::atomic<std::size_t> next{0}, done{0};
    std::atomic<bool> stop{false};
    std::mutex mutex;
    std::condition_variable finishedCv;
    int finished = 0;
    std::exception_ptr failure;

    const auto work = [&] {
        try {
            while (!stop.load(std::memory_order_relaxed)) {
                const std::size_t begin = next.fetch_add(kChunk);
                if (begin >= total) break;
                const std::size_t end = std::min(total, begin + kChunk);
                for (std::size_t i = begin; i < end; ++i) {
                    const std::span<ReferenceVertex> path =
                        paths ? std::span(paths->vertices).subspan(i * budget, budget) : std::span<ReferenceVertex>();
                    out[i] = tracePath(rays[i].origin, rays[i].direction, options.maxBounces, path);
                }
                done.fetch_add(end - begin, std::memory_order_relaxed);
            }
        } catch (...) {
            const std::lock_guard lock(mutex);
            if (!failure) failure = std::current_exception();
            stop = true;
        }
        {
            const std::lock_guard lock(mutex);
            ++finished;
        }
        finishedCv.notify_all();
    };

    {
        std::vector<std::jthread> workers;  // joined when this block ends, also on a throw
        workers.reserve(std::size_t(threads));
        for (int i = 0; i < threads; ++i) workers.emplace_back(work);
        const auto interval = std::chrono::duration<double>(std::max(0.01, options.progressIntervalSeconds));
        try {
            for (;;) {
                bool all = false;
                {
                    std::unique_lock lock(mutex);
                    all = finishedCv.wait_for(lock, interval, [&] { return finished == threads; });
                }
                if (all) break;
                if (options.progress) options.progress(done.load(std::memory_order_relaxed), total);
            }
        } catch (...) {
            stop = true;  // the progress callback threw: let the workers wind down, then rethrow
            throw;
        }
    }
    if (failure) std::rethrow_exception(failure);
    impl_->check("tracing rays");
    if (options.progress) options.progress(total, total);
    return out;
}

Image referenceImage(const Scene& scene, const Image& rendered, std::span<const ReflectionRay> rays,
                     std::span<const ReferenceHit> hits) {
    CT_CHECK(rays.size() == hits.size()) << rays.size() << " rays but " << hits.size() << " reference hits";
    CT_CHECK(rendered.width > 0 && rendered.height > 0 &&
             rendered.rgba.size() == std::size_t(rendered.width) * std::size_t(rendered.height) * 4)
        << "rendered image is " << rendered.width << " x " << rendered.height << " with " << rendered.rgba.size() << " bytes";
    Image out = rendered;
    const std::size_t w = std::size_t(rendered.width), h = std::size_t(rendered.height);
    for (std::size_t i = 0; i < rays.size(); ++i) {
        const ReflectionRay& ray = rays[i];
        CT_CHECK(ray.pixel < w * h) << "ray " << i << " has pixel " << ray.pixel << " outside " << w << " x " << h;
        CT_CHECK(ray.mesh < scene.meshes.size()) << "ray " << i << " leaves mesh " << ray.mesh << " of " << scene.meshes.size();
        const Material& mirror = scene.materials.at(std::size_t(scene.meshes[ray.mesh].material));
        // Exactly compose.frag.glsl: reflectance * reflected radiance, linearToSrgb, 8 bits.
        const glm::vec3 srgb = linearToSrgb(mirror.reflectance * hits[i].radiance);
        const std::size_t x = ray.pixel % w, yFromBottom = ray.pixel / w;
        std::uint8_t* p = &out.rgba[4 * ((h - 1 - yFromBottom) * w + x)];
        p[0] = unorm8(srgb.r);
        p[1] = unorm8(srgb.g);
        p[2] = unorm8(srgb.b);
        p[3] = 255;
    }
    return out;
}

}  // namespace cubetrace
