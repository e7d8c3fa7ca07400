#include "passes/probes.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <string>

#include <cubetrace/error.h>
#include <cubetrace/headless_context.h>

#include "passes/probe_hierarchy.h"

namespace cubetrace {

std::vector<Probe> makeProbes(const Scene& scene, const std::vector<glm::vec3>& centers, bool excludeAllMirrors) {
    std::vector<Probe> probes;
    for (const glm::vec3& c : centers) {
        Probe p{c, {}};
        for (std::size_t i = 0; i < scene.meshes.size(); ++i) {
            const Mesh& mesh = scene.meshes[i];
            if (!scene.isMirror(mesh)) continue;
            if (excludeAllMirrors || (scene.worldBounds(mesh).contains(c) && windingNumber(mesh, c) > 0.5f))
                p.excludedMeshes.push_back(i);
        }
        probes.push_back(std::move(p));
    }
    return probes;
}

std::uint32_t cubeFacesReached(const Bounds& bounds, glm::vec3 center) {
    if (bounds.empty()) return 0;
    const glm::vec3 lo = bounds.min - center, hi = bounds.max - center;
    // Face f sees the directions p with p.M >= |p.S| and p.M >= |p.T| (OpenGL's face table:
    // src/passes/cube_math.h): a convex cone bounded by four planes through C. A box can reach
    // it only when each plane's largest value over the box is >= 0 (a conservative test: some
    // boxes pass that touch the cone's planes only outside it).
    auto maxOver = [&](glm::vec3 n) {
        return std::max(n.x * lo.x, n.x * hi.x) + std::max(n.y * lo.y, n.y * hi.y) + std::max(n.z * lo.z, n.z * hi.z);
    };
    static const glm::vec3 kM[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    static const glm::vec3 kS[6] = {{0, 0, -1}, {0, 0, 1}, {1, 0, 0}, {1, 0, 0}, {1, 0, 0}, {-1, 0, 0}};
    static const glm::vec3 kT[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
    std::uint32_t mask = 0;
    for (int f = 0; f < 6; ++f) {
        const glm::vec3 m = kM[f], s = kS[f], t = kT[f];
        if (maxOver(m - s) >= 0.0f && maxOver(m + s) >= 0.0f && maxOver(m - t) >= 0.0f && maxOver(m + t) >= 0.0f)
            mask |= 1u << f;
    }
    return mask;
}

ProbeBakePass::ProbeBakePass(const gl::ShaderSources& shaders)
    : nearest_(gl::buildProgram(shaders, {.label = "probe bake: layer 0",
                                          .stages = {"probe_bake.vert.glsl", "probe_bake.frag.glsl"},
                                          .defines = {{"PROBE_BAKE_NEAREST", "1"}}})),
      peel_(gl::buildProgram(shaders, {.label = "probe bake: deeper layers", .stages = {"probe_bake.vert.glsl", "probe_bake.frag.glsl"}})) {}

float probeFarPlane(const Bounds& sceneBounds, const std::vector<Probe>& probes) {
    // The diagonal of the box around the scene and the probes bounds every probe-to-point
    // distance, and stays put while probes move inside it (the viewer keeps its bakes then).
    Bounds b = sceneBounds;
    for (const Probe& p : probes) b.extend(p.center);
    return glm::length(b.extent()) * 1.01f + 1e-3f;
}

ProbeSet ProbeBakePass::makeTarget(const Scene& scene, std::vector<Probe> probes, int size, int layers) const {
    CT_CHECK(!probes.empty()) << "a probe set needs at least one probe";
    CT_CHECK(layers >= 1) << "a probe needs at least one layer";
    ProbeSet s;
    s.size = size;
    s.layers = layers;
    s.probes = std::move(probes);
    s.far = probeFarPlane(scene.worldBounds(), s.probes);
    s.near = s.far * kProbeNearFraction;
    const int faces = 6 * int(s.probes.size());
    // Mesa's software rasterizers address a texture with 32-bit byte offsets: past 2 GiB one
    // is refused (GL_OUT_OF_MEMORY) or silently reads back wrong texels. Refused here, with the
    // figures; GPUs take what the probe memory budget allows. The largest texture counts: the
    // surface and the radiance (kProbeTexelBytes a texel of each layer's faces), a third larger
    // than the hierarchy's atlas (3/8 of a face's texels at kProbeHierarchyTexelBytes).
    const glm::ivec2 atlas = hierarchyAtlasSize(size);
    const double slices = double(faces) * double(layers);
    const double largestBytes = std::max(double(size) * double(size) * slices * double(kProbeTexelBytes),
                                         double(atlas.x) * double(atlas.y) * slices * double(kProbeHierarchyTexelBytes));
    CT_CHECK_AS(ErrorKind::Usage, largestBytes < 2147483648.0 || !isSoftwareRenderer())
        << s.probes.size() << " probes of " << size << "² with " << layers << " layers need a "
        << largestBytes / (1024.0 * 1024.0 * 1024.0) << " GiB texture, more than the 2 GiB " << glRenderer()
        << " can address: use a smaller --probe-size, fewer --layers or a smaller --probe-budget";
    auto desc = [&](GLenum target, GLenum format, int count) {
        return gl::TextureDesc{.target = target, .format = format, .width = size, .height = size, .layers = count};
    };
    s.radiance = gl::Texture("probes:radiance", desc(GL_TEXTURE_CUBE_MAP_ARRAY, kProbeRadianceFormat, faces * layers));
    s.surface = gl::Texture("probes:surface", desc(GL_TEXTURE_2D_ARRAY, kProbeSurfaceFormat, faces * layers));
    s.distance = gl::Texture("probes:distance", desc(GL_TEXTURE_CUBE_MAP_ARRAY, GL_R32F, faces));
    s.depth = gl::Texture("probes:depth", desc(GL_TEXTURE_2D_ARRAY, GL_DEPTH_COMPONENT32F, faces));
    // Layered attachments must share one target: every one is a 2D array (views of the cube
    // map arrays where shaders sample cubes).
    s.radianceLayers = gl::Texture::view("probes:radiance as 2D array", s.radiance, GL_TEXTURE_2D_ARRAY);
    s.distanceLayers = gl::Texture::view("probes:distance as 2D array", s.distance, GL_TEXTURE_2D_ARRAY);
    for (int k = 0; k < layers; ++k) {
        const std::string n = std::to_string(k);
        s.radianceSlices.push_back(gl::Texture::view("probes:radiance layer " + n, s.radiance, GL_TEXTURE_2D_ARRAY, faces * k, faces));
        s.surfaceSlices.push_back(gl::Texture::view("probes:surface layer " + n, s.surface, GL_TEXTURE_2D_ARRAY, faces * k, faces));
        s.framebuffers.emplace_back("probes layer " + n);
        const GLuint fb = s.framebuffers.back().id();
        // Whole layered attachments of 6 P layers each: gl_Layer = 6 p + f selects the face.
        // Layer 0 also writes the R32F distance cube map; layer k + 1 peels by reading layer
        // k's surface texels (its own view), so no other target holds a layer's distance.
        glNamedFramebufferTexture(fb, GL_COLOR_ATTACHMENT0, s.radianceSlices.back().id(), 0);
        glNamedFramebufferTexture(fb, GL_COLOR_ATTACHMENT1, s.surfaceSlices.back().id(), 0);
        if (k == 0) glNamedFramebufferTexture(fb, GL_COLOR_ATTACHMENT2, s.distanceLayers.id(), 0);
        glNamedFramebufferTexture(fb, GL_DEPTH_ATTACHMENT, s.depth.id(), 0);
        const GLenum buffers[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, k == 0 ? GL_COLOR_ATTACHMENT2 : GLenum(GL_NONE)};
        glNamedFramebufferDrawBuffers(fb, 3, buffers);
        CT_CHECK(glCheckNamedFramebufferStatus(fb, GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE) << "probe framebuffer incomplete";
    }
    return s;
}

void ProbeBakePass::run(const GpuScene& scene, ProbeSet& s, const std::vector<std::uint32_t>* faces) const {
    CT_CHECK(!faces || faces->size() == s.probes.size()) << "one face mask per probe: " << faces->size() << " for " << s.probes.size();
    const float inf = std::numeric_limits<float>::infinity();
    const float zero[4] = {0, 0, 0, 0};
    const float one = 1.0f;
    const GLuint emptySurface[2] = {0x7F800000u, 0u};  // +inf distance bits: no surface
    std::vector<std::uint32_t> stale(s.probes.size(), kAllFaces);
    if (faces)
        for (std::size_t i = 0; i < s.probes.size(); ++i) stale[i] = (*faces)[i] & kAllFaces;
    std::vector<bool> active(s.probes.size());
    for (std::size_t i = 0; i < s.probes.size(); ++i) active[i] = stale[i] != 0;
    // Per probe, the runs of consecutive faces to bake, as (first face, count): one clear each.
    std::vector<std::vector<std::pair<int, int>>> faceRuns(s.probes.size());
    for (std::size_t i = 0; i < s.probes.size(); ++i)
        for (int f = 0; f < 6; ++f) {
            if (!(stale[i] >> f & 1u)) continue;
            auto& runs = faceRuns[i];
            if (!runs.empty() && runs.back().first + runs.back().second == f)
                ++runs.back().second;
            else
                runs.emplace_back(f, 1);
        }
    // Every layer of a face to bake starts empty: a layer that peels nothing stays so.
    for (std::size_t i = 0; i < s.probes.size(); ++i)
        for (const auto& [f, n] : faceRuns[i]) {
            for (int k = 0; k < s.layers; ++k) {
                const GLint z = GLint(s.probeSlice(k, int(i)) + f);
                glClearTexSubImage(s.radiance.id(), 0, 0, 0, z, s.size, s.size, n, GL_RGBA, GL_FLOAT, zero);
                glClearTexSubImage(s.surface.id(), 0, 0, 0, z, s.size, s.size, n, GL_RG_INTEGER, GL_UNSIGNED_INT, emptySurface);
            }
            glClearTexSubImage(s.distance.id(), 0, 0, 0, GLint(6 * i) + f, s.size, s.size, n, GL_RED, GL_FLOAT, &inf);
        }
    glViewport(0, 0, s.size, s.size);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_CULL_FACE);
    for (const GLuint prog : {nearest_.id(), peel_.id()}) {
        glProgramUniform1f(prog, glGetUniformLocation(prog, "uNear"), s.near);
        glProgramUniform1f(prog, glGetUniformLocation(prog, "uFar"), s.far);
    }
    // Per probe and mesh, the faces to bake that the mesh's bounds reach (none for a mesh it
    // leaves out): each layer's pass draws a mesh only into those. What the probes hold lies in
    // the meshes some face of some probe sees, made anew each time, as a bake of every face
    // would: kept from the bakes before, it kept the old place of a mesh that moved away, and
    // the walks then took rays that leave the scene for unknown.
    s.contents = Bounds{};
    std::vector<std::vector<std::uint32_t>> masks(s.probes.size());
    for (std::size_t i = 0; i < s.probes.size(); ++i) {
        const Probe& p = s.probes[i];
        for (std::size_t m = 0; m < scene.scene().meshes.size(); ++m) {
            const bool excluded = std::find(p.excludedMeshes.begin(), p.excludedMeshes.end(), m) != p.excludedMeshes.end();
            const std::uint32_t reached = excluded ? 0u : cubeFacesReached(scene.meshBounds(m), p.center);
            if (reached != 0) s.contents.extend(scene.meshBounds(m));
            if (active[i]) masks[i].push_back(reached & stale[i]);
        }
    }
    std::vector<gl::Object<gl::traits::Query>> queries;
    for (std::size_t i = 0; i < s.probes.size(); ++i) queries.emplace_back("probe bake samples", GL_ANY_SAMPLES_PASSED);
    for (int k = 0; k < s.layers; ++k) {
        glBindFramebuffer(GL_FRAMEBUFFER, s.framebuffers[std::size_t(k)].id());
        // Layer 0 without the peeling's discard: its depth test runs before the shader.
        const GLuint prog = k == 0 ? nearest_.id() : peel_.id();
        glUseProgram(prog);
        glProgramUniform1i(prog, glGetUniformLocation(prog, "uLayer"), k);
        const GLint centerLoc = glGetUniformLocation(prog, "uProbeCenter"), indexLoc = glGetUniformLocation(prog, "uProbeIndex");
        // Layer k - 1's surface: where it holds nothing (+inf), everything is dropped.
        if (k > 0) glBindTextureUnit(1, s.surfaceSlices[std::size_t(k - 1)].id());
        bool any = false;
        for (std::size_t i = 0; i < s.probes.size(); ++i) {
            if (!active[i]) continue;
            any = true;
            for (const auto& [f, n] : faceRuns[i])
                glClearTexSubImage(s.depth.id(), 0, 0, 0, GLint(6 * i) + f, s.size, s.size, n, GL_DEPTH_COMPONENT, GL_FLOAT, &one);
            const Probe& p = s.probes[i];
            glProgramUniform3fv(prog, centerLoc, 1, &p.center.x);
            glProgramUniform1i(prog, indexLoc, GLint(i));
            const bool last = k + 1 == s.layers;
            if (!last) glBeginQuery(GL_ANY_SAMPLES_PASSED, queries[i].id());
            const std::vector<std::uint32_t>& faces = masks[i];
            scene.drawFaces(prog, [&](std::size_t mesh) { return faces[mesh]; });
            if (!last) glEndQuery(GL_ANY_SAMPLES_PASSED);
        }
        if (!any || k + 1 == s.layers) break;
        // A probe whose layer k is empty everywhere has nothing deeper: its next layers stay
        // empty and are not drawn (rooms rarely need every layer in every probe).
        for (std::size_t i = 0; i < s.probes.size(); ++i) {
            if (!active[i]) continue;
            GLuint samples = 0;
            glGetQueryObjectuiv(queries[i].id(), GL_QUERY_RESULT, &samples);
            active[i] = samples != 0;
        }
        glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_FRAMEBUFFER_BARRIER_BIT);
    }
    glDisable(GL_DEPTH_TEST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

std::vector<float> ProbeBakePass::readDistance(const ProbeSet& s, int probe, int face) {
    std::vector<float> out(std::size_t(s.size) * std::size_t(s.size));
    glGetTextureSubImage(s.distance.id(), 0, 0, 0, probe * 6 + face, s.size, s.size, 1, GL_RED, GL_FLOAT,
                         GLsizei(out.size() * sizeof(float)), out.data());
    return out;
}

namespace {
glm::vec3 octDecode(glm::vec2 e) {
    glm::vec3 n(e, 1.0f - std::abs(e.x) - std::abs(e.y));
    if (n.z < 0.0f) {
        const glm::vec2 sign(n.x >= 0.0f ? 1.0f : -1.0f, n.y >= 0.0f ? 1.0f : -1.0f);
        const glm::vec2 xy = (1.0f - glm::abs(glm::vec2(n.y, n.x))) * sign;
        n.x = xy.x;
        n.y = xy.y;
    }
    return glm::normalize(n);
}
}  // namespace

glm::vec3 unpackProbeNormal(std::uint32_t y) {
    return octDecode(glm::vec2(float((y >> 17) & 0x7FFFu), float((y >> 2) & 0x7FFFu)) / 32766.0f * 2.0f - 1.0f);  // PROBE_NORMAL_STEPS
}

std::vector<std::uint32_t> ProbeSet::slices(int layerCount, const std::vector<std::uint32_t>* faces) const {
    CT_CHECK(!faces || faces->size() == probes.size()) << "one face mask per probe";
    std::vector<std::uint32_t> out;
    for (int k = 0; k < layerCount; ++k)
        for (int p = 0; p < int(probes.size()); ++p)
            for (int f = 0; f < 6; ++f)
                if (!faces || ((*faces)[std::size_t(p)] >> f & 1u)) out.push_back(std::uint32_t(probeSlice(k, p) + f));
    return out;
}

void uploadProbeInfo(const ProbeSet& probes, gl::Buffer& buffer) {
    std::vector<glm::vec4> info;
    for (const Probe& p : probes.probes) info.push_back(glm::vec4(p.center, probes.far));
    const std::size_t bytes = info.size() * sizeof(glm::vec4);
    if (buffer.size() != bytes) buffer = gl::Buffer("probe info", bytes);
    buffer.upload(info.data(), bytes);
}

std::vector<ProbeTexel> ProbeBakePass::readSurface(const ProbeSet& s, int probe, int face, int layer) {
    CT_CHECK(layer >= 0 && layer < s.layers) << "layer " << layer << " of " << s.layers;
    std::vector<glm::uvec2> raw(std::size_t(s.size) * std::size_t(s.size));
    glGetTextureSubImage(s.surface.id(), 0, 0, 0, s.probeSlice(layer, probe) + face, s.size, s.size, 1, GL_RG_INTEGER,
                         GL_UNSIGNED_INT, GLsizei(raw.size() * sizeof(glm::uvec2)), raw.data());
    std::vector<ProbeTexel> out(raw.size());
    for (std::size_t i = 0; i < raw.size(); ++i) {
        ProbeTexel& t = out[i];
        t.distance = std::bit_cast<float>(std::min(raw[i].x & 0x7FFFFFFFu, 0x7F800000u));  // probeDistance
        t.solidInFront = (raw[i].x & 0x80000000u) != 0;
        const std::uint32_t y = raw[i].y;
        t.backFacing = (y & 1u) != 0;
        t.mirror = (y & 2u) != 0;
        if (!std::isinf(t.distance))
            t.normal = unpackProbeNormal(y);
        else {  // PROBE_TEXEL_BESIDE_SURFACE, PROBE_TEXEL_HIDDEN_SHIFT, PROBE_TEXEL_COVER_SHIFT
            t.beside = (y >> 2) & 0xFu;
            t.cover = y >> 16;
            const std::uint32_t hidden = (y >> 6) & 0x3FFu;  // probeHiddenDepth
            if (hidden != 0) t.hidden = std::ldexp(1.0f + float(hidden & 31u) / 32.0f, int(hidden >> 5) - 16);
            const std::uint32_t besideCode = raw[i].x & 0x7FFFFFu;  // probeBesideDepth
            if (besideCode != 0) t.besideDepth = besideCode == 1 ? 0.0f : std::bit_cast<float>(besideCode << 8);
        }
    }
    return out;
}

}  // namespace cubetrace
