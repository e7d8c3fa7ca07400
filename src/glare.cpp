// Glare from mirrors: the exits of one traced frame, then the sun's disk against them
// (include/cubetrace/glare.h; the formulas in docs/glare.md).
#include <cubetrace/glare.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <span>

#include <cubetrace/error.h>

#include "passes/gpu_scene.h"
#include "passes/reflection_target.h"
#include "reference/embree_tracer.h"
#include "reference/rays.h"
#include "reference/shading.h"

namespace cubetrace {
namespace {

float luminance(glm::vec3 linear) { return 0.2126f * linear.r + 0.7152f * linear.g + 0.0722f * linear.b; }

// The path's reflectances after the first mirror, from what it shows of the sky: the methods
// and the reference write throughput x skyRadiance(exit direction) for a path that leaves the
// scene, and the sky is never darker than its ground colour (0.16 and up), so the quotient is
// as precise as the radiance it was stored in (RGBA16F: 2^-11).
glm::vec3 throughputOf(glm::vec3 radiance, glm::vec3 direction) { return radiance / skyRadiance(direction); }

// Any unit vector perpendicular to unit n.
glm::vec3 perpendicular(glm::vec3 n) {
    const glm::vec3 a = std::abs(n.x) < 0.9f ? glm::vec3(1.0f, 0.0f, 0.0f) : glm::vec3(0.0f, 1.0f, 0.0f);
    return glm::normalize(glm::cross(n, a));
}

// Signed area of the intersection of the disk |p| <= r with the triangle (0, a, b): the edge
// a-b is cut where it crosses the circle, and each piece adds a triangle (inside) or a
// circular sector (outside).
double diskTriangleArea(glm::dvec2 a, glm::dvec2 b, double r) {
    const glm::dvec2 d = b - a;
    const double qa = glm::dot(d, d), qb = glm::dot(a, d), qc = glm::dot(a, a) - r * r;
    std::array<double, 4> t{0.0, 0.0, 0.0, 0.0};
    int n = 1;
    if (qa > 0.0) {
        const double disc = qb * qb - qa * qc;
        if (disc > 0.0) {
            const double s = std::sqrt(disc);
            for (const double ti : {(-qb - s) / qa, (-qb + s) / qa})
                if (ti > 0.0 && ti < 1.0) t[std::size_t(n++)] = ti;
        }
    }
    t[std::size_t(n++)] = 1.0;
    double area = 0.0;
    for (int i = 0; i + 1 < n; ++i) {
        const glm::dvec2 p = a + t[std::size_t(i)] * d, q = a + t[std::size_t(i + 1)] * d, mid = 0.5 * (p + q);
        const double cross = p.x * q.y - p.y * q.x;
        if (glm::dot(mid, mid) <= r * r)
            area += 0.5 * cross;
        else
            area += 0.5 * r * r * std::atan2(cross, glm::dot(p, q));
    }
    return area;
}

double diskPolygonArea(std::span<const glm::dvec2> polygon, double r) {
    double area = 0.0;
    for (std::size_t i = 0; i < polygon.size(); ++i) area += diskTriangleArea(polygon[i], polygon[(i + 1) % polygon.size()], r);
    return std::abs(area);
}

// The spherical polygon of `corners` cut to the directions within acos(0.2) = 78 degrees of
// s, projected onto the plane tangent at s (gnomonic: x = p.e1 / p.s, y = p.e2 / p.s). Cut
// in 3-D with the plane p.s = 0.2 (Sutherland-Hodgman): a chord of an edge projects to the
// same line as the edge's great circle, and the cut leaves the sun's disk untouched.
std::vector<glm::dvec2> sunwardPolygon(const std::array<glm::vec3, 4>& corners, glm::dvec3 s, glm::dvec3 e1, glm::dvec3 e2) {
    constexpr double kCut = 0.2;
    std::vector<glm::dvec3> kept;
    for (std::size_t k = 0; k < corners.size(); ++k) {
        const glm::dvec3 p(corners[k]), q(corners[(k + 1) % corners.size()]);
        const double dp = glm::dot(p, s) - kCut, dq = glm::dot(q, s) - kCut;
        if (dp >= 0.0) kept.push_back(p);
        if ((dp >= 0.0) != (dq >= 0.0)) kept.push_back(p + (dp / (dp - dq)) * (q - p));
    }
    std::vector<glm::dvec2> out;
    for (const glm::dvec3& p : kept) out.push_back(glm::dvec2(glm::dot(p, e1), glm::dot(p, e2)) / glm::dot(p, s));
    return out;
}

// Solid angle of the spherical quadrilateral of unit corners, as two triangles (Van Oosterom
// and Strackee 1983: tan(omega / 2) = |a . (b x c)| / (1 + a.b + b.c + c.a)).
double footprintSolidAngle(const std::array<glm::vec3, 4>& corners) {
    auto triangle = [](glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
        return 2.0 * std::atan2(std::abs(glm::dot(a, glm::cross(b, c))), 1.0 + glm::dot(a, b) + glm::dot(b, c) + glm::dot(c, a));
    };
    const glm::dvec3 c0(corners[0]), c1(corners[1]), c2(corners[2]), c3(corners[3]);
    return triangle(c0, c1, c2) + triangle(c0, c2, c3);
}

// How much more than twice the other side's one side's step of the normal's part across the
// eye ray must be to count as a crease (GlareFootprint's smooth-side differences).
constexpr float kCreaseAcross = 0.05f;

// Neighbours whose exits vary smoothly into this one's: they left the scene off the same first
// mirror after as many bounces.
bool sameFamily(const GlareExit& a, const GlareExit& b) {
    return a.kind == GlareExitKind::Sky && b.kind == GlareExitKind::Sky && a.bounces == b.bounces && a.mirror == b.mirror;
}

// A GlareResult summed pixel by pixel: the illuminance and the pixels of the whole view and of
// each first mirror, their illuminance-weighted directions and image positions (turned into
// means by finish()), the brightest pixel, the split by bounces and each pixel's share.
class GlareSums {
public:
    GlareSums(const GlareView& view, GlareResult& out, std::vector<float>* pixelLux) : view_(view), out_(out), pixelLux_(pixelLux) {
        if (pixelLux_) pixelLux_->assign(std::size_t(view.width) * std::size_t(view.height), 0.0f);
    }

    /// `lux` from exit e, seen at the sub-pixel offset (a, b) of its pixel (x right, y up).
    void add(const GlareExit& e, double lux, double a, double b) {
        const glm::dvec2 at(double(e.pixel % std::uint32_t(view_.width)) + 0.5 + a,
                            double(view_.height) - double(e.pixel / std::uint32_t(view_.width)) - 0.5 - b);
        all_.add(out_, lux, e, at);
        mirrors_[e.mirror].add(out_.byMirror[e.mirror], lux, e, at);
        out_.brightestPixelLx = std::max(out_.brightestPixelLx, lux);
        out_.byBounces[int(e.bounces)] += lux;
        if (pixelLux_) (*pixelLux_)[e.pixel] += float(lux);
    }

    void finish() {
        all_.finish(out_);
        for (auto& [mirror, source] : out_.byMirror) mirrors_[mirror].finish(source);
    }

private:
    struct Weighted {
        glm::dvec3 view{0.0};
        glm::dvec2 pixel{0.0};
        void add(GlareSource& source, double lux, const GlareExit& e, glm::dvec2 at) {
            source.illuminanceLx += lux;
            ++source.pixels;
            view += lux * glm::dvec3(e.view);
            pixel += lux * at;
        }
        void finish(GlareSource& source) const {
            if (source.illuminanceLx <= 0.0) return;
            source.direction = glm::vec3(glm::normalize(view));
            source.pixel = glm::vec2(pixel / source.illuminanceLx);
        }
    };
    const GlareView& view_;
    GlareResult& out_;
    std::vector<float>* pixelLux_;
    Weighted all_;
    std::map<std::uint32_t, Weighted> mirrors_;
};

}  // namespace

glm::vec3 GlareFootprint::exit(float a, float b, bool* covered) const {
    if (!straight) {
        if (covered) *covered = true;
        const float u = a + 0.5f, v = b + 0.5f;
        return glm::normalize((1.0f - u) * (1.0f - v) * corners[0] + u * (1.0f - v) * corners[1] + u * v * corners[2] +
                              (1.0f - u) * v * corners[3]);
    }
    const glm::vec3 eye = glm::normalize(view + a * viewDx + b * viewDy);
    glm::vec3 t = across + a * acrossDx + b * acrossDy;
    t -= glm::dot(t, eye) * eye;
    const float t2 = glm::dot(t, t);
    if (covered) *covered = t2 < 1.0f;
    // Past the silhouette the normal stops at edge-on: the exit is the eye ray itself.
    const glm::vec3 n = t2 < 1.0f ? t - std::sqrt(1.0f - t2) * eye : t / std::sqrt(t2);
    return glm::normalize(eye - 2.0f * glm::dot(eye, n) * n);
}

bool methodRecordsExits(std::string_view method) {
    for (const MethodInfo& m : reflectionMethods())
        if (m.name == method) return m.recordsExits;
    return false;
}

glm::vec3 sunDirection(double azimuthDegrees, double elevationDegrees) {
    const double az = glm::radians(azimuthDegrees), el = glm::radians(elevationDegrees);
    return glm::normalize(glm::vec3(glm::dvec3(std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el))));
}

GlareView glareView(const Scene& scene, const Camera& camera, const FrameCapture& capture, const GlareViewOptions& options) {
    const std::size_t pixels = std::size_t(capture.width) * std::size_t(capture.height);
    CT_CHECK_AS(ErrorKind::Usage, capture.width > 0 && capture.height > 0 && capture.position.size() == pixels &&
                                      capture.normal.size() == pixels && capture.ids.size() == pixels &&
                                      capture.hit.size() == pixels && capture.reflection.size() == pixels &&
                                      capture.info.size() == pixels)
        << "glareView: incomplete capture of a " << capture.width << "x" << capture.height << " frame";
    CT_CHECK_AS(ErrorKind::Usage, glm::length(capture.eye - camera.position) <= 1e-4f * std::max(1.0f, glm::length(camera.position)))
        << "glareView: the camera at " << camera.position.x << "," << camera.position.y << "," << camera.position.z
        << " is not the one the frame was drawn from";
    GlareView view;
    view.width = capture.width;
    view.height = capture.height;
    view.camera = camera;

    const std::vector<ReflectionRay> rays = reflectionRays(capture);

    std::vector<ReferenceHit> reference;
    if (options.reference) {
        const ReferenceTracer tracer(scene);
        reference = tracer.trace(rays, {.maxBounces = options.bounces, .progress = options.progress});
    }

    view.exits.resize(rays.size());
    std::vector<std::int32_t> exitAt(pixels, -1);
    for (std::size_t i = 0; i < rays.size(); ++i) {
        const ReflectionRay& ray = rays[i];
        GlareExit& e = view.exits[i];
        e.pixel = ray.pixel;
        e.mirror = ray.mesh;
        exitAt[ray.pixel] = std::int32_t(i);
        RayStatus status;
        glm::vec3 direction, radiance;
        if (options.reference) {
            status = reference[i].status;
            direction = reference[i].direction;
            radiance = reference[i].radiance;
            e.bounces = std::uint8_t(reference[i].bounces);
        } else {
            const glm::vec4 h = capture.hit[ray.pixel];
            status = RayStatus(int(h.w + 0.5f));
            direction = glm::vec3(h);
            radiance = glm::vec3(capture.reflection[ray.pixel]);
            e.bounces = std::uint8_t(unpackRayInfo(capture.info[ray.pixel].y).bounces);
        }
        const Material& first = scene.materials.at(std::size_t(scene.meshes.at(ray.mesh).material));
        if (e.bounces == 0 && status == RayStatus::Hit) {
            const glm::vec3 end = options.reference ? reference[i].position : glm::vec3(capture.hit[ray.pixel]);
            e.segment = glm::length(end - ray.origin);
            e.reflectance = luminance(first.reflectance);
        }
        if (status == RayStatus::Sky) {
            CT_CHECK_AS(ErrorKind::Usage, glm::length(direction) > 0.5f)
                << "glareView: pixel " << ray.pixel << " left the scene without an exit direction: the frame's method does "
                << "not record exits (methodRecordsExits)";
            e.kind = GlareExitKind::Sky;
            e.direction = glm::normalize(direction);
            if (e.bounces == 0) e.segment = std::numeric_limits<float>::infinity();
            // Straight off the first mirror, the path's reflectance is that mirror's; after more
            // bounces it is read from the radiance.
            const glm::vec3 later = e.bounces == 0 ? glm::vec3(1.0f) : throughputOf(radiance, e.direction);
            e.reflectance = std::max(0.0f, luminance(first.reflectance * later));
            ++view.sky;
        } else if (status == RayStatus::Unresolved) {
            e.kind = GlareExitKind::Unresolved;
            ++view.unresolved;
        } else {
            e.kind = GlareExitKind::Blocked;
            ++view.blocked;
        }
    }

    // The eye's rays through pixel centres and pixel edges, unprojected exactly as the G-buffer
    // was drawn, give each pixel's view direction and solid angle.
    const CameraUniforms cam = makeCameraUniforms(camera, scene.worldBounds(), capture.width, capture.height);
    auto eyeDirection = [&](double x, double y) {
        const glm::dvec4 ndc(2.0 * x / capture.width - 1.0, 2.0 * y / capture.height - 1.0, 0.0, 1.0);
        const glm::dvec4 w = glm::dmat4(cam.worldFromClip) * ndc;
        return glm::normalize(glm::dvec3(w) / w.w - glm::dvec3(camera.position));
    };
    for (GlareExit& e : view.exits) {
        const double x = double(e.pixel % std::uint32_t(capture.width)), y = double(e.pixel / std::uint32_t(capture.width));
        e.view = glm::vec3(eyeDirection(x + 0.5, y + 0.5));
        const glm::dvec3 ex = eyeDirection(x + 1.0, y + 0.5) - eyeDirection(x, y + 0.5);
        const glm::dvec3 ey = eyeDirection(x + 0.5, y + 1.0) - eyeDirection(x + 0.5, y);
        e.solidAngle = float(glm::length(glm::cross(ex, ey)));
    }

    // Footprints (GlareFootprint; docs/glare.md, "Footprints"): each model's terms from the
    // pixel's neighbours, central differences where both sides have one, one-sided at an edge.
    const int w = capture.width, h = capture.height;
    auto at = [&](int x, int y) -> std::int32_t { return x < 0 || y < 0 || x >= w || y >= h ? -1 : exitAt[std::size_t(y * w + x)]; };
    auto difference = [](const std::optional<glm::vec3>& lo, const glm::vec3& mid, const std::optional<glm::vec3>& hi) {
        if (lo && hi) return 0.5f * (*hi - *lo);
        if (hi) return *hi - mid;
        if (lo) return mid - *lo;
        return glm::vec3(0.0f);
    };
    // The part of a mirror pixel's (camera-facing) normal across its eye ray.
    auto across = [&](std::int32_t j) {
        const glm::vec3 n(capture.normal[rays[std::size_t(j)].pixel]), v = view.exits[std::size_t(j)].view;
        return n - glm::dot(n, v) * v;
    };
    for (std::size_t i = 0; i < view.exits.size(); ++i) {
        GlareExit& e = view.exits[i];
        if (e.kind != GlareExitKind::Sky && !(e.kind == GlareExitKind::Blocked && e.bounces == 0)) continue;
        GlareFootprint& f = e.footprint;
        const int x = int(e.pixel % std::uint32_t(w)), y = int(e.pixel / std::uint32_t(w));
        f.straight = e.bounces == 0;
        f.view = e.view;
        f.viewDx = glm::vec3(0.5 * (eyeDirection(x + 1.5, y + 0.5) - eyeDirection(x - 0.5, y + 0.5)));
        f.viewDy = glm::vec3(0.5 * (eyeDirection(x + 0.5, y + 1.5) - eyeDirection(x + 0.5, y - 0.5)));
        if (f.straight) {
            // The mirror's normal over its own pixels, whatever became of their paths, but not
            // across a crease. Over a smooth surface the part across changes evenly from pixel
            // to pixel (linearly over a sphere's outline); where one side's step is more than
            // twice the other's (and more than kCreaseAcross), that side is another facet, and
            // the difference is taken on the smooth side alone.
            f.across = across(std::int32_t(i));
            auto sameMirror = [&](int px, int py) {
                const std::int32_t j = at(px, py);
                return j >= 0 && rays[std::size_t(j)].mesh == e.mirror ? std::optional<glm::vec3>(across(j)) : std::nullopt;
            };
            auto smooth = [&](int sx, int sy) {
                std::optional<glm::vec3> lo = sameMirror(x - sx, y - sy), hi = sameMirror(x + sx, y + sy);
                if (lo && hi) {
                    const float down = glm::length(f.across - *lo), up = glm::length(*hi - f.across);
                    if (up > 2.0f * down + kCreaseAcross) hi.reset();
                    else if (down > 2.0f * up + kCreaseAcross) lo.reset();
                }
                return difference(lo, f.across, hi);
            };
            f.acrossDx = smooth(1, 0);
            f.acrossDy = smooth(0, 1);
            view.thin += e.kind == GlareExitKind::Sky && ((!sameMirror(x - 1, y) && !sameMirror(x + 1, y)) ||
                                                          (!sameMirror(x, y - 1) && !sameMirror(x, y + 1)));
            auto originOf = [&](int px, int py) {
                const std::int32_t j = at(px, py);
                return j >= 0 && rays[std::size_t(j)].mesh == e.mirror ? std::optional<glm::vec3>(rays[std::size_t(j)].origin) : std::nullopt;
            };
            f.origin = rays[i].origin;
            f.originDx = difference(originOf(x - 1, y), f.origin, originOf(x + 1, y));
            f.originDy = difference(originOf(x, y - 1), f.origin, originOf(x, y + 1));
        } else {
            auto family = [&](int px, int py) {
                const std::int32_t j = at(px, py);
                return j >= 0 && sameFamily(e, view.exits[std::size_t(j)]) ? std::optional<glm::vec3>(view.exits[std::size_t(j)].direction)
                                                                             : std::nullopt;
            };
            glm::vec3 du = difference(family(x - 1, y), e.direction, family(x + 1, y));
            glm::vec3 dv = difference(family(x, y - 1), e.direction, family(x, y + 1));
            if (!(glm::length(glm::cross(du, dv)) > 0.0f)) {
                // No neighbour left the same way: the footprint of a flat mirror.
                const glm::vec3 a = perpendicular(e.direction), b = glm::cross(e.direction, a);
                du = std::sqrt(e.solidAngle) * a;
                dv = std::sqrt(e.solidAngle) * b;
            }
            constexpr std::array<glm::ivec2, 4> kCorners = {glm::ivec2(-1, -1), glm::ivec2(1, -1), glm::ivec2(1, 1), glm::ivec2(-1, 1)};
            for (std::size_t k = 0; k < 4; ++k) {
                const glm::ivec2 c = kCorners[k];
                const auto a = family(x + c.x, y), b = family(x, y + c.y), d = family(x + c.x, y + c.y);
                // Shared with the neighbours where all four left the same way, so their
                // footprints tile the sky; extrapolated at the edge of the family.
                const glm::vec3 corner = a && b && d ? e.direction + *a + *b + *d : e.direction + 0.5f * float(c.x) * du + 0.5f * float(c.y) * dv;
                f.corners[k] = glm::normalize(corner);
            }
        }
        // The spread: the exits at the corners and edge midpoints, with a margin for what the
        // model bends between them.
        const glm::vec3 centre = f.exit(0.0f, 0.0f);
        float spread = 0.0f;
        for (const float a : {-0.5f, 0.0f, 0.5f})
            for (const float b : {-0.5f, 0.0f, 0.5f})
                spread = std::max(spread, std::acos(std::clamp(glm::dot(f.exit(a, b), centre), -1.0f, 1.0f)));
        f.spread = 1.25f * spread;
    }
    return view;
}

GlareResult evaluateGlare(const GlareView& view, const Sun& sun, std::vector<float>* pixelLux) {
    CT_CHECK_AS(ErrorKind::Usage, sun.diameterDegrees >= kMinSunDiameterDegrees && sun.diameterDegrees < 90.0)
        << "sun diameter " << sun.diameterDegrees << " degrees: must be in [" << kMinSunDiameterDegrees
        << ", 90) (a smaller source: a lamp, KHR_lights_punctual)";
    CT_CHECK_AS(ErrorKind::Usage, std::isfinite(sun.illuminanceLx) && sun.illuminanceLx >= 0.0)
        << "sun illuminance " << sun.illuminanceLx << " lx: must be finite and >= 0";
    GlareResult out;
    const glm::dvec3 s = glm::normalize(glm::dvec3(sun.direction));
    const double radius = glm::radians(0.5 * sun.diameterDegrees);
    // 2 pi (1 - cos r), written so that it does not cancel for a small disk.
    const double sunSolidAngle = 4.0 * std::numbers::pi * std::sin(0.5 * radius) * std::sin(0.5 * radius);
    const double luminance = sun.illuminanceLx / sunSolidAngle;  // cd/m^2, uniform over the disk
    // The sun's neighbourhood of the sky in gnomonic coordinates (the plane tangent at the sun,
    // directions projected through the centre): the disk is a circle of radius tan(radius).
    const glm::dvec3 e1 = glm::dvec3(perpendicular(glm::vec3(s))), e2 = glm::cross(s, e1);
    const double diskRadius = std::tan(radius);
    GlareSums sums(view, out, pixelLux);
    const double diskArea = std::numbers::pi * diskRadius * diskRadius;
    // The fraction of the rectangle [a0, a1] x [b0, b1] of a pixel (in pixels) that shows the
    // sun: its exits as the quadrilateral between its corners' where that is finer than the
    // sun, else the sum over its quarters that can reach the sun.
    // Halving a pixel 8 times: cells of 1/256 pixel, below any footprint that matters.
    constexpr int kMaxDepth = 8;
    struct Cell {
        const GlareFootprint& f;
        const glm::dvec3 &s, &e1, &e2;
        double radius, diskRadius, diskArea;
        double fraction(float a0, float b0, float a1, float b1, int depth) const {
            bool covered = false;
            const glm::dvec3 centre(f.exit(0.5f * (a0 + a1), 0.5f * (b0 + b1), &covered));
            const std::array<glm::vec3, 4> corners = {f.exit(a0, b0), f.exit(a1, b0), f.exit(a1, b1), f.exit(a0, b1)};
            double spread = 0.0;
            for (const glm::vec3& c : corners) spread = std::max(spread, std::acos(std::clamp(glm::dot(glm::dvec3(c), centre), -1.0, 1.0)));
            if (spread < 0.5 * std::numbers::pi && glm::dot(centre, s) < std::cos(radius + 1.25 * spread + 1e-6)) return 0.0;
            if (spread > radius && depth < kMaxDepth) {
                const float am = 0.5f * (a0 + a1), bm = 0.5f * (b0 + b1);
                return 0.25 * (fraction(a0, b0, am, bm, depth + 1) + fraction(am, b0, a1, bm, depth + 1) +
                               fraction(a0, bm, am, b1, depth + 1) + fraction(am, bm, a1, b1, depth + 1));
            }
            if (!covered) return 0.0;  // past the mirror's silhouette
            const double area = footprintSolidAngle(corners);
            if (!(area > 0.0)) return 0.0;
            // The part within 78 degrees of the sun in gnomonic coordinates: great circles
            // project to straight lines, and within the sun's disk the projection keeps areas.
            const std::vector<glm::dvec2> polygon = sunwardPolygon(corners, s, e1, e2);
            if (polygon.size() < 3) return 0.0;
            const double overlap = diskPolygonArea(polygon, diskRadius);
            return overlap > 1e-9 * diskArea ? std::min(1.0, overlap / area) : 0.0;
        }
    };
    for (const GlareExit& e : view.exits) {
        if (e.kind != GlareExitKind::Sky || e.reflectance <= 0.0f) continue;
        const GlareFootprint& f = e.footprint;
        // Cull the pixel: all its exits lie within `spread` of its centre's.
        const glm::dvec3 d(f.exit(0.0f, 0.0f));
        if (f.spread < 0.5 * std::numbers::pi && glm::dot(d, s) < std::cos(radius + double(f.spread) + 1e-6)) continue;
        const double fraction = Cell{f, s, e1, e2, radius, diskRadius, diskArea}.fraction(-0.5f, -0.5f, 0.5f, 0.5f, 0);
        if (fraction <= 0.0) continue;
        const double seen = double(e.solidAngle) * fraction;  // sr of sun in this pixel, seen from the eye
        const double lux = luminance * double(e.reflectance) * seen;
        sums.add(e, lux, 0.0, 0.0);
        out.solidAngleSr += seen;
    }
    sums.finish();
    return out;
}

GlareResult evaluateLampGlare(const GlareView& view, const PunctualLight& lamp, std::vector<float>* pixelLux) {
    GlareResult out;
    GlareSums sums(view, out, pixelLux);
    const double intensity = double(lamp.intensity) * double(luminance(lamp.color));  // cd
    if (!(intensity > 0.0)) return out;
    const glm::dvec3 p(lamp.position);
    for (const GlareExit& e : view.exits) {
        const GlareFootprint& f = e.footprint;
        if (!f.straight || !(e.segment > 0.0f) || e.reflectance <= 0.0f) continue;  // NaN: unknown
        const glm::dvec3 o(f.origin), w = p - o;
        const double distance = glm::length(w);
        if (!(distance < double(e.segment)) || distance <= 0.0) continue;  // blocked before the lamp
        // Cull: the tube's directions lie within `spread` of the centre's, its origins within
        // the pixel's own size, so the lamp's direction must be within both.
        const double reach = double(f.spread) + 1.5 * 0.5 * double(glm::length(f.originDx) + glm::length(f.originDy)) / distance;
        if (reach < 0.5 * std::numbers::pi && glm::dot(glm::dvec3(f.exit(0.0f, 0.0f)), w / distance) < std::cos(reach)) continue;
        // The sub-pixel point (a, b) whose ray passes through the lamp: Newton's method on the
        // part of (lamp - origin) across the ray, in a frame across the centre's ray.
        const glm::dvec3 r0(f.exit(0.0f, 0.0f));
        const glm::dvec3 u1(perpendicular(glm::vec3(r0))), u2 = glm::cross(r0, u1);
        auto miss = [&](double a, double b) {
            const glm::dvec3 q = p - (o + a * glm::dvec3(f.originDx) + b * glm::dvec3(f.originDy));
            const glm::dvec3 r(f.exit(float(a), float(b)));
            const glm::dvec3 g = q - glm::dot(q, r) * r;
            return glm::dvec2(glm::dot(g, u1), glm::dot(g, u2));
        };
        double a = 0.0, b = 0.0;
        constexpr double kStep = 1e-3;
        bool converged = false;
        for (int it = 0; it < 12 && !converged; ++it) {
            const glm::dvec2 g = miss(a, b);
            if (glm::length(g) <= 1e-5 * distance) {
                converged = true;
                break;
            }
            const glm::dvec2 ja = (miss(a + kStep, b) - g) / kStep, jb = (miss(a, b + kStep) - g) / kStep;
            const double det = ja.x * jb.y - ja.y * jb.x;
            if (!(std::abs(det) > 0.0)) break;
            const double da = (g.x * jb.y - g.y * jb.x) / det, db = (ja.x * g.y - ja.y * g.x) / det;
            a = std::clamp(a - da, -1.5, 1.5);
            b = std::clamp(b - db, -1.5, 1.5);
        }
        // Half-open: a lamp on the edge between two pixels counts in one of them. Each pixel's
        // footprint is its own model, and Newton stops within about 0.002 of a pixel, so the two
        // pixels' solutions for one lamp on their edge differ by that much: the edge is moved a
        // hundredth of a pixel past that, both edges alike (a lamp on one was counted twice, or
        // in neither pixel).
        constexpr double kFrom = -0.5 - 0.01, kTo = 0.5 - 0.01;
        if (!converged || a < kFrom || a >= kTo || b < kFrom || b >= kTo) continue;
        bool covered = false;
        const glm::dvec3 r(f.exit(float(a), float(b), &covered));
        const glm::dvec3 q = p - (o + a * glm::dvec3(f.originDx) + b * glm::dvec3(f.originDy));
        const double along = glm::dot(q, r);
        if (!covered || !(along > 0.0)) continue;
        // The tube's cross-section at the lamp, per pixel: how origin and direction move with a
        // and b, carried out to the lamp's distance. Central differences over a quarter pixel:
        // the exits are floats, and a direction moves by only ~1e-3 over a quarter pixel.
        constexpr double h = 0.25;
        auto exitAt = [&](double da, double db) { return glm::dvec3(f.exit(float(a + da), float(b + db))); };
        const glm::dvec3 ra = (exitAt(h, 0.0) - exitAt(-h, 0.0)) / (2.0 * h), rb = (exitAt(0.0, h) - exitAt(0.0, -h)) / (2.0 * h);
        const glm::dvec3 ta = glm::dvec3(f.originDx) + along * ra, tb = glm::dvec3(f.originDy) + along * rb;
        const double area = std::abs(glm::dot(glm::cross(ta, tb), r));
        if (!(area > 0.0)) continue;
        // The lamp's intensity toward the mirror point: a spot's cone (the glTF falloff), the
        // range's window (its recommended smooth cutoff).
        const glm::dvec3 toMirror = -q / glm::length(q);
        double toward = intensity;
        if (lamp.spot) {
            const double cosOuter = std::cos(double(lamp.outerConeRadians)), cosInner = std::cos(double(lamp.innerConeRadians));
            const double scale = 1.0 / std::max(1e-3, cosInner - cosOuter);
            const double k = std::clamp((glm::dot(toMirror, glm::dvec3(lamp.direction)) - cosOuter) * scale, 0.0, 1.0);
            toward *= k * k;
        }
        if (lamp.range > 0.0f) toward *= std::clamp(1.0 - std::pow(glm::length(q) / double(lamp.range), 4.0), 0.0, 1.0);
        if (!(toward > 0.0)) continue;
        const double lux = toward * double(e.reflectance) * double(e.solidAngle) / area;
        sums.add(e, lux, a, b);
    }
    sums.finish();
    return out;
}

}  // namespace cubetrace
