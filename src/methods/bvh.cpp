#include "methods/bvh.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <embree3/rtcore.h>

#include <cubetrace/error.h>

#include "passes/gpu_scene.h"

namespace cubetrace {

namespace {

void appendMesh(const Scene& scene, std::size_t meshIndex, BvhBuildInput& out) {
    const Mesh& mesh = scene.meshes[meshIndex];
    // worldVertices() is what GpuScene uploads and what the G-buffer rasterizes: the BVH must
    // hold bit-identical positions, or a ray could slip between the drawn and the traced surface.
    const std::vector<WorldVertex> world = worldVertices(mesh);
    for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
        const std::uint32_t* i = &mesh.indices[3 * t];
        out.triangles.push_back({world[i[0]].position, world[i[1]].position, world[i[2]].position,
                                 std::uint32_t(meshIndex), std::uint32_t(t)});
    }
}

// ---- build nodes, allocated by Embree's thread-local allocator ------------------------------
// Embree frees that memory with the RTCBVH, without running destructors: the nodes must be
// trivially destructible. Both kinds start with `leaf`, so a void* from Embree can be read as
// either (common initial sequence of standard-layout types).

struct BuildNode {
    bool leaf;
};

struct BuildInner {
    bool leaf;  // false
    unsigned childCount;
    const BuildNode* children[2];
    RTCBounds bounds[2];
};

struct BuildLeaf {
    bool leaf;  // true
    unsigned count;
    // `count` input triangle indices follow the struct in the same allocation.
    std::uint32_t* prims() { return reinterpret_cast<std::uint32_t*>(this + 1); }
    const std::uint32_t* prims() const { return reinterpret_cast<const std::uint32_t*>(this + 1); }
};

// The callbacks run on Embree's worker threads and must not throw through Embree's C
// interface; they only fill in the node they are given. A branching factor above the two
// requested would be an Embree bug; it is recorded and reported after the build.
struct BuildState {
    std::atomic<bool> badChildCount{false};
};

void* createNode(RTCThreadLocalAllocator alloc, unsigned childCount, void* user) {
    auto* node = static_cast<BuildInner*>(rtcThreadLocalAlloc(alloc, sizeof(BuildInner), alignof(BuildInner)));
    node->leaf = false;
    node->childCount = childCount;
    if (childCount > 2) static_cast<BuildState*>(user)->badChildCount = true;
    return node;
}

void setNodeChildren(void* nodePtr, void** children, unsigned childCount, void*) {
    auto* node = static_cast<BuildInner*>(nodePtr);
    for (unsigned i = 0; i < childCount && i < 2; ++i) node->children[i] = static_cast<const BuildNode*>(children[i]);
}

void setNodeBounds(void* nodePtr, const RTCBounds** bounds, unsigned childCount, void*) {
    auto* node = static_cast<BuildInner*>(nodePtr);
    for (unsigned i = 0; i < childCount && i < 2; ++i) node->bounds[i] = *bounds[i];
}

void* createLeaf(RTCThreadLocalAllocator alloc, const RTCBuildPrimitive* prims, size_t count, void*) {
    auto* leaf = static_cast<BuildLeaf*>(
        rtcThreadLocalAlloc(alloc, sizeof(BuildLeaf) + count * sizeof(std::uint32_t), alignof(BuildLeaf)));
    leaf->leaf = true;
    leaf->count = unsigned(count);
    for (size_t i = 0; i < count; ++i) leaf->prims()[i] = prims[i].primID;
    return leaf;
}

// ---- Embree handles -------------------------------------------------------------------------

struct DeviceDeleter {
    void operator()(RTCDevice d) const { rtcReleaseDevice(d); }
};
struct BvhDeleter {
    void operator()(RTCBVH b) const { rtcReleaseBVH(b); }
};
using DevicePtr = std::unique_ptr<RTCDeviceTy, DeviceDeleter>;
using BvhPtr = std::unique_ptr<RTCBVHTy, BvhDeleter>;

// The first error message Embree reported, for the exception (rtcGetDeviceError gives the
// code only).
struct ErrorLog {
    std::mutex mutex;
    std::string message;
};

void onEmbreeError(void* user, RTCError, const char* message) {
    auto* log = static_cast<ErrorLog*>(user);
    const std::lock_guard lock(log->mutex);
    if (log->message.empty() && message) log->message = message;
}

void checkDevice(RTCDevice device, ErrorLog& log, const char* what) {
    const RTCError code = rtcGetDeviceError(device);
    CT_CHECK(code == RTC_ERROR_NONE) << "Embree " << what << " failed (RTCError " << int(code) << "): " << log.message;
}

// ---- flattening -----------------------------------------------------------------------------

struct Flattener {
    FlatBvh& out;

    // Appends `node` (whose bounds its parent knows) and its subtree; returns its index.
    std::int32_t add(const BuildNode* node, const RTCBounds& b, int depth) {
        CT_CHECK(depth <= kBvhMaxDepth) << "BVH deeper than " << kBvhMaxDepth << " levels";
        const auto index = std::int32_t(out.nodes.size());
        out.nodes.push_back({{b.lower_x, b.lower_y, b.lower_z}, 0, {b.upper_x, b.upper_y, b.upper_z}, 0});
        out.depth = std::max(out.depth, depth);
        if (node->leaf) {
            const auto* leaf = reinterpret_cast<const BuildLeaf*>(node);
            CT_CHECK(leaf->count > 0) << "Embree made an empty BVH leaf";
            out.nodes[std::size_t(index)].first = std::int32_t(out.triangleOrder.size());
            out.nodes[std::size_t(index)].count = std::int32_t(leaf->count);
            out.triangleOrder.insert(out.triangleOrder.end(), leaf->prims(), leaf->prims() + leaf->count);
            ++out.leafCount;
            return index;
        }
        const auto* inner = reinterpret_cast<const BuildInner*>(node);
        CT_CHECK(inner->childCount == 2) << "Embree made a BVH node with " << inner->childCount << " children";
        add(inner->children[0], inner->bounds[0], depth + 1);  // lands at index + 1
        out.nodes[std::size_t(index)].first = add(inner->children[1], inner->bounds[1], depth + 1);
        return index;
    }
};

}  // namespace

BvhBuildInput gatherTriangles(const Scene& scene) {
    BvhBuildInput input;
    input.triangles.reserve(scene.triangleCount());
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) appendMesh(scene, m, input);
    return input;
}

BvhBuildInput gatherTriangles(const Scene& scene, std::span<const std::size_t> meshes) {
    BvhBuildInput input;
    for (const std::size_t m : meshes) {
        CT_CHECK(m < scene.meshes.size()) << "mesh index " << m << " out of range (scene '" << scene.name << "' has "
                                          << scene.meshes.size() << " meshes)";
        appendMesh(scene, m, input);
    }
    return input;
}

FlatBvh buildBvh(const BvhBuildInput& input, const BvhBuildOptions& options) {
    FlatBvh out;
    const std::size_t n = input.triangles.size();
    if (n == 0) return out;  // no nodes: the traversal misses at once
    CT_CHECK(n < std::size_t(INT32_MAX)) << n << " triangles are more than a BVH index can address";
    CT_CHECK(options.maxLeafSize >= 1 && options.maxLeafSize <= RTC_BUILD_MAX_PRIMITIVES_PER_LEAF)
        << "BVH leaf size " << options.maxLeafSize << " outside 1.." << int(RTC_BUILD_MAX_PRIMITIVES_PER_LEAF);

    std::vector<RTCBuildPrimitive> prims(n);
    RTCBounds rootBounds{INFINITY, INFINITY, INFINITY, 0.0f, -INFINITY, -INFINITY, -INFINITY, 0.0f};
    for (std::size_t i = 0; i < n; ++i) {
        const BvhInputTriangle& t = input.triangles[i];
        const glm::vec3 lo = glm::min(t.v0, glm::min(t.v1, t.v2)), hi = glm::max(t.v0, glm::max(t.v1, t.v2));
        prims[i] = {lo.x, lo.y, lo.z, 0u, hi.x, hi.y, hi.z, std::uint32_t(i)};
        rootBounds = {std::min(rootBounds.lower_x, lo.x), std::min(rootBounds.lower_y, lo.y),
                      std::min(rootBounds.lower_z, lo.z), 0.0f,
                      std::max(rootBounds.upper_x, hi.x), std::max(rootBounds.upper_y, hi.y),
                      std::max(rootBounds.upper_z, hi.z), 0.0f};
    }

    ErrorLog log;
    const DevicePtr device(rtcNewDevice(nullptr));
    CT_CHECK(device) << "rtcNewDevice failed (RTCError " << int(rtcGetDeviceError(nullptr)) << ")";
    rtcSetDeviceErrorFunction(device.get(), onEmbreeError, &log);
    const BvhPtr bvh(rtcNewBVH(device.get()));
    checkDevice(device.get(), log, "rtcNewBVH");

    BuildState state;
    RTCBuildArguments args = rtcDefaultBuildArguments();
    args.byteSize = sizeof(args);
    // HIGH quality is the full binned SAH; it would add spatial splits only with a
    // splitPrimitive callback and spare array capacity. Without them every triangle sits in
    // exactly one leaf, which keeps the GPU triangle array a permutation of the input.
    args.buildQuality = RTC_BUILD_QUALITY_HIGH;
    args.maxBranchingFactor = 2;
    args.maxDepth = kBvhMaxDepth;
    args.sahBlockSize = 1;
    args.minLeafSize = 1;
    args.maxLeafSize = unsigned(options.maxLeafSize);
    args.traversalCost = options.traversalCost;
    args.intersectionCost = options.intersectionCost;
    args.bvh = bvh.get();
    args.primitives = prims.data();
    args.primitiveCount = n;
    args.primitiveArrayCapacity = n;
    args.createNode = createNode;
    args.setNodeChildren = setNodeChildren;
    args.setNodeBounds = setNodeBounds;
    args.createLeaf = createLeaf;
    args.splitPrimitive = nullptr;
    args.buildProgress = nullptr;
    args.userPtr = &state;
    const void* root = rtcBuildBVH(&args);
    checkDevice(device.get(), log, "rtcBuildBVH");
    CT_CHECK(root) << "rtcBuildBVH returned no root for " << n << " triangles";
    CT_CHECK(!state.badChildCount) << "Embree made a BVH node with more than 2 children";

    // The builder reports each child's bounds to its parent only; the root's are the union of
    // all triangles (the same float min/max, so they contain every child exactly).
    out.nodes.reserve(2 * n / std::size_t(options.maxLeafSize) + 1);
    out.triangleOrder.reserve(n);
    Flattener{out}.add(static_cast<const BuildNode*>(root), rootBounds, 0);
    CT_CHECK(out.triangleOrder.size() == n)
        << "BVH leaves hold " << out.triangleOrder.size() << " triangles, the input has " << n;
    return out;
}

gl::Defines bvhDefines() {
    return {{"BVH_STACK_SIZE", std::to_string(kBvhMaxDepth)},
            {"BVH_NODE_BYTES", std::to_string(sizeof(BvhNode))},
            {"BVH_TRIANGLE_BYTES", std::to_string(sizeof(GpuBvhTriangle))},
            {"BVH_ATTRIBUTE_BYTES", std::to_string(sizeof(GpuBvhAttributes))}};
}

BvhGpuArrays makeBvhGpuArrays(const Scene& scene, const BvhBuildInput& input, const FlatBvh& bvh) {
    // World normals and uvs of each mesh the BVH uses, computed once per mesh.
    std::vector<std::vector<WorldVertex>> world(scene.meshes.size());
    for (const BvhInputTriangle& t : input.triangles)
        if (world[t.mesh].empty()) world[t.mesh] = worldVertices(scene.meshes[t.mesh]);

    BvhGpuArrays out;
    out.triangles.reserve(bvh.triangleOrder.size());
    out.attributes.reserve(bvh.triangleOrder.size());
    for (const std::uint32_t i : bvh.triangleOrder) {
        const BvhInputTriangle& t = input.triangles[i];
        const Mesh& mesh = scene.meshes[t.mesh];
        out.triangles.push_back({t.v0, t.mesh, t.v1, t.prim, t.v2, std::uint32_t(mesh.material)});
        GpuBvhAttributes a{};
        for (int k = 0; k < 3; ++k) {
            const WorldVertex& v = world[t.mesh][mesh.indices[3 * std::size_t(t.prim) + std::size_t(k)]];
            a.normalU[k] = glm::vec4(v.normal, v.uv.x);
            a.v[k] = v.uv.y;
        }
        out.attributes.push_back(a);
    }
    return out;
}

GpuBvh::GpuBvh(const Scene& scene, const BvhBuildInput& input, std::string_view label, const BvhBuildOptions& options)
    : GpuBvh(scene, std::vector<BvhBuildInput>{input}, label, options) {}

GpuBvh::GpuBvh(const Scene& scene, const std::vector<BvhBuildInput>& parts, std::string_view label,
               const BvhBuildOptions& options)
    : label_(label), options_(options), partCount_(parts.size()) {
    std::vector<Part> built;
    for (const BvhBuildInput& input : parts) built.push_back(buildPart(scene, input));
    upload(built);
    // Kept for rebuild() to skip unchanged parts; a single part is always rebuilt whole.
    if (built.size() > 1) parts_ = std::move(built);
}

void GpuBvh::rebuild(const Scene& scene, const std::vector<BvhBuildInput>& parts, const std::vector<bool>& rebuild) {
    CT_CHECK(parts.size() == partCount_ && rebuild.size() == partCount_)
        << label_ << ": " << parts.size() << " parts and " << rebuild.size() << " flags for " << partCount_ << " parts";
    buildMs_ = 0.0;
    // Everything is built before anything is replaced: a build that throws leaves the BVH as it was.
    std::vector<std::optional<Part>> fresh(partCount_);
    for (std::size_t p = 0; p < partCount_; ++p) {
        if (rebuild[p])
            fresh[p] = buildPart(scene, parts[p]);
        else
            CT_CHECK(p < parts_.size()) << label_ << ": part " << p << " must be rebuilt (a single-part BVH keeps no copy)";
    }
    if (parts_.empty()) {
        std::vector<Part> all;
        for (std::optional<Part>& part : fresh) all.push_back(std::move(*part));
        upload(all);
        return;
    }
    for (std::size_t p = 0; p < partCount_; ++p)
        if (fresh[p]) parts_[p] = std::move(*fresh[p]);
    upload(parts_);
}

GpuBvh::Part GpuBvh::buildPart(const Scene& scene, const BvhBuildInput& input) {
    const auto start = std::chrono::steady_clock::now();
    Part part;
    part.bvh = buildBvh(input, options_);
    buildMs_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    part.arrays = makeBvhGpuArrays(scene, input, part.bvh);
    return part;
}

void GpuBvh::upload(const std::vector<Part>& parts) {
    std::vector<BvhNode> nodes;
    BvhGpuArrays all;
    roots_.clear();
    depth_ = 0;
    for (const Part& part : parts) {
        // Concatenated parts keep their own root: leaves index triangles past the earlier
        // parts' triangles, inner nodes their second child past the earlier parts' nodes (the
        // first child, at index + 1, stays right after its parent).
        const auto nodeOffset = std::int32_t(nodes.size()), triangleOffset = std::int32_t(all.triangles.size());
        roots_.push_back(part.bvh.nodes.empty() ? -1 : nodeOffset);
        for (BvhNode n : part.bvh.nodes) {
            n.first += n.count > 0 ? triangleOffset : nodeOffset;
            nodes.push_back(n);
        }
        all.triangles.insert(all.triangles.end(), part.arrays.triangles.begin(), part.arrays.triangles.end());
        all.attributes.insert(all.attributes.end(), part.arrays.attributes.begin(), part.arrays.attributes.end());
        depth_ = std::max(depth_, part.bvh.depth);
    }
    // The old buffers go first, so a rebuild never holds two copies of a large scene.
    nodes_ = gl::Buffer();
    triangles_ = gl::Buffer();
    attributes_ = gl::Buffer();
    nodes_ = gl::Buffer(label_ + " nodes", nodes.size() * sizeof(BvhNode), nodes.data(), 0);
    triangles_ = gl::Buffer(label_ + " triangles", all.triangles.size() * sizeof(GpuBvhTriangle), all.triangles.data(), 0);
    attributes_ = gl::Buffer(label_ + " attributes", all.attributes.size() * sizeof(GpuBvhAttributes), all.attributes.data(), 0);
    nodeCount_ = nodes.size();
    triangleCount_ = all.triangles.size();
}

void GpuBvh::bind() const {
    // Whole buffers: an empty BVH's one-byte node buffer reads as zero nodes in bvh.glsl.
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, binding::kSsboBvhNodes, nodes_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, binding::kSsboBvhTriangles, triangles_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, binding::kSsboBvhAttributes, attributes_.id());
}

}  // namespace cubetrace
