// ParticleFX against an independent CPU ray marcher: a ray-marched CPU reference of the same
// particle set (>= 100 particles, mixed sizes, intersecting geometry) matches the rendered image
// with RMSE <= 3 %, and the marcher converges to the closed-form opacity of a spherical
// billboard (Umenhoffer et al. 2006, eq. 3).
//
// The scene: 160 lit smoke and dust particles (radii 0.15..0.9, 6:1) in and around a rotated
// box standing on a ground plane, seen by a perspective look-at camera at 256 x 192. The host
// owns the geometry: it only writes the plane's and the box's depth into its depth target
// (from the analytic intersection of every pixel's ray) and clears its RGBA32F colour target
// to a known background. opal_particle_renderer_render draws the particles in
// SPHERICAL_PERSPECTIVE mode (true pixel rays, as the marcher's) with RIM_FADE density, and
// once more with CONSTANT density.
//
// The reference does not call Opal's optics (opal_particle_render_reference,
// opal_particle_opacity): for each pixel's ray through the pixel centre it marches the union
// of the particles' media from the near plane to the analytic scene distance (plane, box or
// the far plane), accumulating transmittance T and in-scattered radiance. The medium of a
// particle along a ray is its model's extinction: RIM_FADE tau (1 - d/r), constant along the
// ray inside the sphere (d the ray's distance to the centre: the paper's eq. 3 read as a
// per-ray density); CONSTANT tau. Overlapping media add; scattering is
// albedo x extinction; the in-scattered radiance of a scattering event is
// C = E p_HG(mu, g) + L_ambient (one directional light, mu = cos(light, ray direction)),
// which is the same for every point of a ray. So
//     pixel.rgb = C S + T B,   pixel.a = 1 - T,   S = integral of T(t) sum_j a_j sigma_j(t) dt,
// B the host's background (cleared with alpha 0, so the target's alpha is the coverage).
//
// What the renderer does differently: it composites the particles one after another, back
// to front by centre depth (eq. 1, "over"), each with its own chord's opacity. The total
// transmittance is the same product of exponentials either way, and where particles do not
// overlap, or overlap with equal albedos, the radiance is the same too ((1 - T) a C). They
// differ only where spheres of different albedo (smoke 0.2, dust 0.9) overlap: the marcher
// mixes the media, "over" puts the farther one entirely behind the nearer one. That is what
// the 3 % tolerance absorbs; the test also composites the marcher's chords with "over" on
// the CPU (its own code, from the header's model) to show how much of the error is this
// model difference and how much the renderer.
//
// The error: RMSE over all W x H pixels and the three colour channels of (rendered pixel -
// reference pixel), divided by the mean over the same pixels and channels of the reference
// pixel (the radiance reaching the eye: particles plus the attenuated background). Asserted
// <= 3 % on GL and on Vulkan. Discriminating cases that must FAIL the 3 % bound by a margin:
// the same particles in PLANAR mode (quads at the centre's depth, hard depth test) and in
// SPHERICAL_PERSPECTIVE mode without the host's geometry depth (the depth target left at
// its cleared far value). GL against Vulkan: <= 2/255 per channel at every pixel. The
// background is dark (about 0.03) so that the particles carry most of the mean (about 0.06 of
// 0.085); a bright background would dilute the relative error.
//
// Measured on llvmpipe (GL 4.5 / OSMesa and lavapipe alike, to 4 digits): RIM_FADE 1.09 %,
// CONSTANT 2.23 %; the CPU "over" of the marcher's chords differs from the march by the same
// 1.09 % and from the rendered image by 3e-6, i.e. the whole error is the over-versus-mixing
// difference. PLANAR 12.1 %, no host depth 69 %, SPHERICAL (paper rays) 27.6 %. The march with
// 4x coarser steps moves by 1.3e-4. The case takes about 0.7 s per backend.
#include "core/math.h"
#include "cts.h"
#include "scene_reference.h"

#include <opal/opal_particles.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

namespace opal::cts {
namespace {

constexpr uint32_t kWidth = 256;
constexpr uint32_t kHeight = 192;
constexpr double kFovY = 0.6;
constexpr float kNear = 0.5f;
constexpr float kFar = 60.0f;
constexpr double kPi = 3.14159265358979323846;
constexpr double kTolerance = 0.03;
constexpr double kCrossBackendTolerance = 2.0 / 255.0;
// The marcher's largest step along the ray (world units) and the coarser one of the
// convergence check.
constexpr double kStep = 0.01;
constexpr double kCoarseStep = 0.04;

struct Vec3 {
    double x = 0, y = 0, z = 0;
};
Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 cross(Vec3 a, Vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
Vec3 normalized(Vec3 a) { return (1.0 / std::sqrt(dot(a, a))) * a; }

enum class Profile { RimFade, Constant };

struct Particle {
    Vec3 center;
    double radius = 0, extinction = 0, albedo = 0;
};

// A box standing on the ground, rotated about the vertical axis through its centre.
struct Box {
    Vec3 center{0.3, 0.7, -0.2};
    Vec3 half{0.9, 0.7, 0.8};
    double yaw = 0.5;  // radians
    // World -> box frame (rotation by -yaw about y).
    Vec3 to_local(Vec3 p) const {
        const double c = std::cos(yaw), s = std::sin(yaw);
        return {c * p.x - s * p.z, p.y, s * p.x + c * p.z};
    }
    // Signed distance of a world point to the box surface (negative inside).
    double distance(Vec3 world) const {
        const Vec3 p = to_local(world - center);
        const Vec3 q{std::fabs(p.x) - half.x, std::fabs(p.y) - half.y, std::fabs(p.z) - half.z};
        const Vec3 outside{std::max(q.x, 0.0), std::max(q.y, 0.0), std::max(q.z, 0.0)};
        return std::sqrt(dot(outside, outside)) + std::min(std::max(q.x, std::max(q.y, q.z)), 0.0);
    }
    // Ray entry distance (slab test in the box frame), or +infinity.
    double intersect(Vec3 origin, Vec3 direction) const {
        const Vec3 o = to_local(origin - center), d = to_local(direction);
        double t0 = -1e300, t1 = 1e300;
        const double os[3] = {o.x, o.y, o.z}, ds[3] = {d.x, d.y, d.z}, hs[3] = {half.x, half.y, half.z};
        for (int i = 0; i < 3; ++i) {
            if (std::fabs(ds[i]) < 1e-300) {
                if (std::fabs(os[i]) > hs[i]) return INFINITY;
                continue;
            }
            double a = (-hs[i] - os[i]) / ds[i], b = (hs[i] - os[i]) / ds[i];
            if (a > b) std::swap(a, b);
            t0 = std::max(t0, a);
            t1 = std::min(t1, b);
        }
        if (t0 > t1 || t1 <= 0) return INFINITY;
        return t0 > 0 ? t0 : INFINITY;  // the eye is outside the box
    }
};

struct Scene {
    std::vector<Particle> particles;
    Box box;
    Vec3 eye{0.6, 2.4, 8.6}, target{0.0, 0.9, 0.0}, up{0.0, 1.0, 0.0};
    Vec3 light_direction{-0.35, 0.55, -0.76};  // towards the light, world space
    double irradiance[3] = {3.3, 3.0, 2.55};
    double ambient[3] = {0.12, 0.14, 0.2};
    double phase_g = 0.45;
    double background[3] = {0.024, 0.03, 0.042};
};

// A fixed linear congruential sequence in [0, 1).
struct Sequence {
    uint32_t state;
    double next() {
        state = state * 1664525u + 1013904223u;
        return double(state >> 8) / double(1u << 24);
    }
};

// 160 particles: the first 40 in and around the box, the rest over the ground around it.
// Radii 0.15 * 6^u (0.15..0.9); extinction such that the unclipped centre optical depth
// 2 tau r lies in 0.3..1.1. Dust (albedo 0.9) below about 1 unit above the ground, smoke
// (albedo 0.2) above, the boundary jittered by +-0.15: particles of equal albedo overlap a lot,
// smoke and dust overlap along the boundary (where "over" and mixing differ).
Scene make_scene() {
    Scene scene;
    Sequence random{20261214u};
    for (int i = 0; i < 160; ++i) {
        Particle p;
        if (i < 40) {
            p.center = {scene.box.center.x + (2 * random.next() - 1) * 1.5, 0.2 + 1.6 * random.next(),
                        scene.box.center.z + (2 * random.next() - 1) * 1.4};
        } else {
            p.center = {-3.0 + 6.0 * random.next(), -0.25 + 2.6 * random.next(), -3.0 + 6.0 * random.next()};
        }
        p.radius = 0.15 * std::pow(6.0, random.next());
        p.extinction = (0.15 + 0.4 * random.next()) / p.radius;
        p.albedo = p.center.y + 0.3 * (random.next() - 0.5) < 1.0 ? 0.9 : 0.2;
        scene.particles.push_back(p);
    }
    return scene;
}

// The camera: look-at view, symmetric perspective (the backend's clip range, standard depth).
struct View {
    Vec3 eye, forward, right, up;
    double tan_half = 0, aspect = 0;
    Camera camera;
};

View make_view(TestContext& t, const Scene& scene) {
    View view;
    view.eye = scene.eye;
    view.forward = normalized(scene.target - scene.eye);
    view.right = normalized(cross(view.forward, scene.up));
    view.up = cross(view.right, view.forward);
    view.tan_half = std::tan(kFovY / 2);
    view.aspect = double(kWidth) / kHeight;
    const float eye[3] = {float(scene.eye.x), float(scene.eye.y), float(scene.eye.z)};
    const float target[3] = {float(scene.target.x), float(scene.target.y), float(scene.target.z)};
    const float up[3] = {float(scene.up.x), float(scene.up.y), float(scene.up.z)};
    view.camera.view = core::mat4_look_at(eye, target, up);
    view.camera.zero_to_one = t.is_vulkan();
    view.camera.near_plane = kNear;
    view.camera.far_plane = kFar;
    view.camera.projection =
        core::mat4_perspective(float(kFovY), float(view.aspect), kNear, kFar, view.camera.zero_to_one, false, false);
    return view;
}

// The unit world-space ray through the centre of pixel (x, y); row 0 is NDC y = -1.
Vec3 pixel_ray(const View& view, uint32_t x, uint32_t y) {
    const double nx = 2.0 * (x + 0.5) / kWidth - 1.0, ny = 2.0 * (y + 0.5) / kHeight - 1.0;
    return normalized(view.forward + (nx * view.tan_half * view.aspect) * view.right + (ny * view.tan_half) * view.up);
}

// Distance along a unit ray from the eye to the first opaque surface (ground y = 0 or the
// box), +infinity when there is none.
double geometry_distance(const Scene& scene, Vec3 origin, Vec3 direction) {
    double t = INFINITY;
    if (direction.y < 0 && origin.y > 0) t = -origin.y / direction.y;
    return std::min(t, scene.box.intersect(origin, direction));
}

double henyey_greenstein(double mu, double g) {
    return (1 - g * g) / (4 * kPi * std::pow(1 + g * g - 2 * g * mu, 1.5));
}

struct Chord {
    double t0, t1, sigma, albedo, center_depth;
    uint32_t index;
};

// The chords of a ray through the particles' spheres, clipped to [t_begin, t_end], each with
// its model's extinction (constant along the ray). *cut (optional): whether t_end falls
// inside a sphere (the ray's surface point lies in a particle).
void ray_chords(const Scene& scene, Profile profile, Vec3 origin, Vec3 direction, Vec3 forward, double t_begin,
                double t_end, std::vector<Chord>* chords, bool* cut = nullptr) {
    chords->clear();
    if (cut) *cut = false;
    for (uint32_t i = 0; i < scene.particles.size(); ++i) {
        const Particle& p = scene.particles[i];
        const Vec3 to_center = p.center - origin;
        const double closest = dot(to_center, direction);
        const double d2 = std::max(0.0, dot(to_center, to_center) - closest * closest);
        if (d2 >= p.radius * p.radius) continue;
        const double d = std::sqrt(d2), w = std::sqrt(p.radius * p.radius - d2);
        if (cut && closest - w < t_end && t_end < closest + w) *cut = true;
        const double t0 = std::max(t_begin, closest - w), t1 = std::min(t_end, closest + w);
        if (t1 <= t0) continue;
        const double sigma = profile == Profile::RimFade ? p.extinction * (1 - d / p.radius) : p.extinction;
        chords->push_back({t0, t1, sigma, p.albedo, dot(to_center, forward), i});
    }
}

struct RayResult {
    double scattered = 0;      // S = integral of T sigma_s dt (multiplied by C for radiance)
    double transmittance = 1;  // T
};

// The marcher: midpoint steps of at most `step` between consecutive chord ends (the medium is
// piecewise constant along a ray and changes only there, so the steps are aligned to those
// points); the medium at each step's midpoint is the sum of the chords that contain it.
// Transmittance over a step: exp(-sigma_t h), exact; in-scattering: T(midpoint) sigma_s h.
RayResult march(const std::vector<Chord>& chords, double step, std::vector<double>* breaks) {
    RayResult result;
    if (chords.empty()) return result;
    breaks->clear();
    for (const Chord& c : chords) {
        breaks->push_back(c.t0);
        breaks->push_back(c.t1);
    }
    std::sort(breaks->begin(), breaks->end());
    for (size_t k = 0; k + 1 < breaks->size(); ++k) {
        const double a = (*breaks)[k], b = (*breaks)[k + 1];
        if (!(b > a)) continue;
        const int n = std::max(1, int(std::ceil((b - a) / step)));
        const double h = (b - a) / n;
        for (int s = 0; s < n; ++s) {
            const double mid = a + (s + 0.5) * h;
            double sigma_t = 0, sigma_s = 0;
            for (const Chord& c : chords)
                if (c.t0 <= mid && mid < c.t1) {
                    sigma_t += c.sigma;
                    sigma_s += c.sigma * c.albedo;
                }
            if (sigma_t == 0) break;  // no medium anywhere in this segment
            result.scattered += result.transmittance * std::exp(-sigma_t * h / 2) * sigma_s * h;
            result.transmittance *= std::exp(-sigma_t * h);
        }
    }
    return result;
}

// The renderer's model on the same chords (eq. 1): each particle's opacity from its own chord,
// composited back to front by centre depth (largest first, equal depths in array order).
RayResult composite_over(std::vector<Chord> chords) {
    std::stable_sort(chords.begin(), chords.end(), [](const Chord& a, const Chord& b) {
        return a.center_depth != b.center_depth ? a.center_depth > b.center_depth : a.index < b.index;
    });
    RayResult result;
    for (const Chord& c : chords) {
        const double alpha = 1 - std::exp(-c.sigma * (c.t1 - c.t0));
        result.scattered = alpha * c.albedo + (1 - alpha) * result.scattered;
        result.transmittance *= 1 - alpha;
    }
    return result;
}

struct Reference {
    tools::Image marched;       // the ray marcher (step kStep)
    tools::Image coarse;        // the ray marcher (step kCoarseStep), for the convergence check
    tools::Image over;          // the marcher's chords composited with "over"
    std::vector<float> window;  // host depth target: window depths of the analytic geometry
    // Pixels whose ray meets the geometry inside a particle (the "intersection" pixels).
    std::vector<uint8_t> cut;
};

void store(const Scene& scene, double mu, const RayResult& r, float* pixel) {
    const double phase = henyey_greenstein(mu, scene.phase_g);
    for (int c = 0; c < 3; ++c) {
        const double in_scattered = scene.irradiance[c] * phase + scene.ambient[c];
        pixel[c] = float(in_scattered * r.scattered + r.transmittance * scene.background[c]);
    }
    pixel[3] = float(1 - r.transmittance);
}

Reference make_reference(const Scene& scene, const View& view, Profile profile) {
    Reference ref;
    ref.marched = ref.coarse = ref.over = tools::Image(kWidth, kHeight);
    ref.window.assign(size_t(kWidth) * kHeight, 1.0f);
    ref.cut.assign(size_t(kWidth) * kHeight, 0);
    const Vec3 light = normalized(scene.light_direction);
    std::vector<Chord> chords;
    std::vector<double> breaks;
    for (uint32_t y = 0; y < kHeight; ++y)
        for (uint32_t x = 0; x < kWidth; ++x) {
            const Vec3 v = pixel_ray(view, x, y);
            const double cos_forward = dot(v, view.forward);  // depth per unit of distance
            const double t_geometry = geometry_distance(scene, view.eye, v);
            const double t_far = kFar / cos_forward;
            const double t_end = std::min(t_geometry, t_far);
            if (t_geometry < t_far)
                ref.window[size_t(y) * kWidth + x] = float(window_depth_at(view.camera, t_geometry * cos_forward));
            bool cut = false;
            ray_chords(scene, profile, view.eye, v, view.forward, kNear / cos_forward, t_end, &chords, &cut);
            ref.cut[size_t(y) * kWidth + x] = cut && t_geometry < t_far ? 1 : 0;
            const double mu = dot(light, v);
            store(scene, mu, march(chords, kStep, &breaks), ref.marched.at(x, y));
            store(scene, mu, march(chords, kCoarseStep, &breaks), ref.coarse.at(x, y));
            store(scene, mu, composite_over(chords), ref.over.at(x, y));
        }
    return ref;
}

// RMSE over all pixels (or those with mask[p] != 0) and the RGB channels of (a - b), divided
// by the mean of b's RGB over the same pixels.
double relative_rmse(const tools::Image& a, const tools::Image& b, const std::vector<uint8_t>* mask = nullptr) {
    double squares = 0, sum = 0;
    size_t count = 0;
    const size_t pixels = size_t(a.width) * a.height;
    for (size_t p = 0; p < pixels; ++p) {
        if (mask && !(*mask)[p]) continue;
        ++count;
        for (int c = 0; c < 3; ++c) {
            const double d = double(a.rgba[p * 4 + c]) - b.rgba[p * 4 + c];
            squares += d * d;
            sum += b.rgba[p * 4 + c];
        }
    }
    return count && sum > 0 ? std::sqrt(squares / (3.0 * count)) / (sum / (3.0 * count)) : INFINITY;
}

// RMSE of the alpha channel (absolute: alpha is the coverage 1 - T).
double alpha_rmse(const tools::Image& a, const tools::Image& b) {
    double squares = 0;
    const size_t pixels = size_t(a.width) * a.height;
    for (size_t p = 0; p < pixels; ++p) {
        const double d = double(a.rgba[p * 4 + 3]) - b.rgba[p * 4 + 3];
        squares += d * d;
    }
    return std::sqrt(squares / pixels);
}

struct SceneStats {
    double radius_ratio = 0;
    uint32_t cut_by_ground = 0, cut_by_box = 0, overlapping_pairs = 0, mixed_albedo_pairs = 0;
};

SceneStats scene_stats(const Scene& scene) {
    SceneStats stats;
    double r_min = 1e30, r_max = 0;
    for (size_t i = 0; i < scene.particles.size(); ++i) {
        const Particle& p = scene.particles[i];
        r_min = std::min(r_min, p.radius);
        r_max = std::max(r_max, p.radius);
        if (std::fabs(p.center.y) < p.radius) ++stats.cut_by_ground;
        if (std::fabs(scene.box.distance(p.center)) < p.radius) ++stats.cut_by_box;
        for (size_t j = i + 1; j < scene.particles.size(); ++j) {
            const Particle& q = scene.particles[j];
            const Vec3 d = p.center - q.center;
            if (std::sqrt(dot(d, d)) < p.radius + q.radius) {
                ++stats.overlapping_pairs;
                if (p.albedo != q.albedo) ++stats.mixed_albedo_pairs;
            }
        }
    }
    stats.radius_ratio = r_max / r_min;
    return stats;
}

struct Batch {
    std::vector<float> x, y, z, radius, extinction, albedo;
};

Batch make_batch(const Scene& scene) {
    Batch b;
    for (const Particle& p : scene.particles) {
        b.x.push_back(float(p.center.x));
        b.y.push_back(float(p.center.y));
        b.z.push_back(float(p.center.z));
        b.radius.push_back(float(p.radius));
        b.extinction.push_back(float(p.extinction));
        b.albedo.push_back(float(p.albedo));
    }
    return b;
}

opal_particle_draw_desc draw_desc(const Scene& scene, const Batch& batch, uint32_t mode, uint32_t profile) {
    opal_particle_draw_desc desc;
    opal_particle_draw_desc_defaults(&desc);
    desc.count = uint32_t(batch.x.size());
    desc.kind = OPAL_PARTICLE_KIND_SCATTERING;
    desc.billboard_mode = mode;
    desc.density_profile = profile;
    desc.phase_function = OPAL_PARTICLE_PHASE_FUNCTION_HENYEY_GREENSTEIN;
    desc.phase_g = float(scene.phase_g);
    desc.position_x = batch.x.data();
    desc.position_y = batch.y.data();
    desc.position_z = batch.z.data();
    desc.radius = batch.radius.data();
    desc.extinction = batch.extinction.data();
    desc.albedo = batch.albedo.data();
    const Vec3 l = scene.light_direction;
    desc.light_direction[0] = float(l.x);
    desc.light_direction[1] = float(l.y);
    desc.light_direction[2] = float(l.z);
    for (int c = 0; c < 3; ++c) {
        desc.light_irradiance[c] = float(scene.irradiance[c]);
        desc.ambient_radiance[c] = float(scene.ambient[c]);
    }
    return desc;
}

// One host frame: clear to the background (alpha 0) and far depth, write `window` (or leave
// the cleared depth: no geometry), draw, read back.
tools::Image render(TestContext& t, opal_particle_renderer renderer, const Scene& scene, const View& view,
                    const opal_particle_draw_desc& desc, const std::vector<float>* window) {
    hosts::Host& host = t.host();
    tools::Image image(kWidth, kHeight);
    const float clear[4] = {float(scene.background[0]), float(scene.background[1]), float(scene.background[2]), 0.0f};
    if (!t.check(host.clear_targets(clear, 1.0f), "clear_targets: " + host.error())) return image;
    if (window && !t.check(host.write_depth(*window), "write_depth: " + host.error())) return image;
    const void* targets = host.begin_frame();
    if (!t.check(targets != nullptr, "host begin_frame: " + host.error())) return image;
    const opal_frame_desc frame = make_frame_desc(view.camera, targets);
    t.check_ok(opal_particle_renderer_render(renderer, &frame, &desc), "opal_particle_renderer_render");
    t.check(host.end_frame(), "host end_frame: " + host.error());
    std::vector<float> rgba;
    t.check(host.read_color(&rgba), "host read_color: " + host.error());
    if (rgba.size() == image.rgba.size()) image.rgba = rgba;
    return image;
}

// Known answers of the marcher on single rays (so that the reference itself can fail).
void marcher_known_answers(TestContext& t) {
    Scene scene;
    scene.particles = {{{0.0, 0.0, -5.0}, 1.0, 1.0, 0.5}};
    std::vector<Chord> chords;
    std::vector<double> breaks;
    // Ray-marcher agreement: d = 0.3, Zs = z_p + 0.2, tau = r = 1, rim fade: alpha = 0.554143.
    const Vec3 origin{0.3, 0.0, 0.0}, down{0.0, 0.0, -1.0};
    ray_chords(scene, Profile::RimFade, origin, down, down, 0.0, 5.2, &chords);
    const RayResult rim = march(chords, kStep, &breaks);
    t.metric_at_most("marcher_rim_fade_alpha_error_vs_0.554143", std::fabs((1 - rim.transmittance) - 0.554143), 2e-6);
    // Lit (albedo 0.5, S = a alpha for one particle): S = 0.277072.
    t.metric_at_most("marcher_rim_fade_scattered_error_vs_0.277072", std::fabs(rim.scattered - 0.2770715), 2e-6);
    // Constant density, centre ray, nothing clipped: alpha = 1 - e^-2 = 0.864665 (the full chord).
    ray_chords(scene, Profile::Constant, Vec3{}, down, down, 0.0, 100.0, &chords);
    t.metric_at_most("marcher_constant_center_alpha_error_vs_0.864665",
                     std::fabs((1 - march(chords, kStep, &breaks).transmittance) - 0.864665), 2e-6);
    // Two overlapping absorbers of different albedo on one ray (chords [4, 6] and [5, 7],
    // sigma 1 each): T = e^-4 either way; mixed S = 0.9 (1 - e^-1) + e^-1 (0.55 (1 - e^-2))
    // + e^-3 0.2 (1 - e^-1) = 0.750154, "over" (far 0.2 behind near 0.9) gives
    // 0.9 (1 - e^-2) + e^-2 0.2 (1 - e^-2) = 0.801602: the model difference the tolerance absorbs.
    // The midpoint in-scattering's relative error per step is (sigma h)^2 / 24 (1.7e-5 here).
    scene.particles = {{{0.0, 0.0, -5.0}, 1.0, 1.0, 0.9}, {{0.0, 0.0, -6.0}, 1.0, 1.0, 0.2}};
    ray_chords(scene, Profile::Constant, Vec3{}, down, down, 0.0, 100.0, &chords);
    const RayResult mixed = march(chords, kStep, &breaks), over = composite_over(chords);
    const double e1 = std::exp(-1.0), e2 = std::exp(-2.0), e3 = std::exp(-3.0);
    const double mixed_expected = 0.9 * (1 - e1) + e1 * 0.55 * (1 - e2) + e3 * 0.2 * (1 - e1);
    const double over_expected = 0.9 * (1 - e2) + e2 * 0.2 * (1 - e2);
    t.metric_at_most("marcher_overlap_transmittance_error", std::fabs(mixed.transmittance - std::exp(-4.0)), 1e-9);
    t.metric_at_most("marcher_overlap_scattered_error", std::fabs(mixed.scattered - mixed_expected), 3e-5);
    t.metric_at_most("over_overlap_scattered_error", std::fabs(over.scattered - over_expected), 1e-9);
}

void raymarch_case(TestContext& t) {
    const auto start = std::chrono::steady_clock::now();
    marcher_known_answers(t);
    const Scene scene = make_scene();
    const SceneStats stats = scene_stats(scene);
    t.metric_at_least("scene_particles", double(scene.particles.size()), 100);
    t.metric_at_least("scene_radius_ratio", stats.radius_ratio, 4.0);
    t.metric_at_least("scene_particles_cut_by_ground", stats.cut_by_ground, 10);
    t.metric_at_least("scene_particles_cut_by_box", stats.cut_by_box, 5);
    t.metric_at_least("scene_overlapping_pairs", stats.overlapping_pairs, 50);
    t.metric_at_least("scene_overlapping_pairs_of_smoke_and_dust", stats.mixed_albedo_pairs, 20);

    if (!t.check(t.host().create_targets(kWidth, kHeight, hosts::ColorFormat::RGBA32F, hosts::DepthFormat::Depth32F),
                 "create_targets: " + t.host().error()))
        return;
    opal_particle_renderer_desc renderer_desc = {};
    renderer_desc.header = {OPAL_STRUCTURE_TYPE_PARTICLE_RENDERER_DESC, sizeof(renderer_desc), nullptr};
    opal_particle_renderer renderer = nullptr;
    if (!t.check_ok(opal_particle_renderer_create(t.backend(), &renderer_desc, &renderer),
                    "opal_particle_renderer_create"))
        return;
    const View view = make_view(t, scene);
    const Batch batch = make_batch(scene);

    const auto cpu_start = std::chrono::steady_clock::now();
    const Reference rim = make_reference(scene, view, Profile::RimFade);
    const Reference constant = make_reference(scene, view, Profile::Constant);
    const double cpu_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - cpu_start).count();

    // The reference has converged: the 4x coarser march changes it by far less than the tolerance.
    const double convergence =
        std::max(relative_rmse(rim.coarse, rim.marched), relative_rmse(constant.coarse, constant.marched));
    t.metric_at_most("marcher_step_0.04_vs_0.01_relative_rmse", convergence, 1e-3);
    const double model_gap = relative_rmse(rim.over, rim.marched);

    const auto draw = [&](uint32_t mode, uint32_t profile, const std::vector<float>* window) {
        return render(t, renderer, scene, view, draw_desc(scene, batch, mode, profile), window);
    };
    const uint32_t perspective = OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL_PERSPECTIVE;
    const uint32_t rim_fade = OPAL_PARTICLE_DENSITY_PROFILE_RIM_FADE;
    const tools::Image rendered = draw(perspective, rim_fade, &rim.window);
    const tools::Image rendered_constant = draw(perspective, OPAL_PARTICLE_DENSITY_PROFILE_CONSTANT, &rim.window);
    const tools::Image planar = draw(OPAL_PARTICLE_BILLBOARD_MODE_PLANAR, rim_fade, &rim.window);
    const tools::Image no_geometry = draw(perspective, rim_fade, nullptr);  // the depth target left at far
    const tools::Image paper = draw(OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, rim_fade, &rim.window);

    const double rmse = relative_rmse(rendered, rim.marched);
    const double rmse_constant = relative_rmse(rendered_constant, constant.marched);
    const double rmse_vs_over = relative_rmse(rendered, rim.over);
    const double rmse_constant_vs_over = relative_rmse(rendered_constant, constant.over);
    const double rmse_planar = relative_rmse(planar, rim.marched);
    const double rmse_no_geometry = relative_rmse(no_geometry, rim.marched);
    const double rmse_paper = relative_rmse(paper, rim.marched);
    // The same over the intersection pixels only (the geometry's surface inside a particle).
    size_t cut_pixels = 0;
    for (uint8_t c : rim.cut) cut_pixels += c;
    const double cut_rmse = relative_rmse(rendered, rim.marched, &rim.cut);
    const double cut_rmse_constant = relative_rmse(rendered_constant, constant.marched, &rim.cut);
    const double cut_rmse_planar = relative_rmse(planar, rim.marched, &rim.cut);
    const double cut_rmse_no_geometry = relative_rmse(no_geometry, rim.marched, &rim.cut);
    const double coverage_rmse = alpha_rmse(rendered, rim.marched);

    // The acceptance bound (measured on llvmpipe, GL and Vulkan alike: RIM_FADE 1.09 %,
    // CONSTANT 2.23 %; all of it is the over-versus-mixing difference, see below).
    t.metric_at_most("rim_fade_vs_raymarch_relative_rmse", rmse, kTolerance);
    t.metric_at_most("constant_vs_raymarch_relative_rmse", rmse_constant, kTolerance);
    // Over the intersection pixels alone (measured 0.90 % and 1.25 %).
    t.metric_at_most("intersection_pixels_rim_fade_vs_raymarch_relative_rmse", cut_rmse, kTolerance);
    t.metric_at_most("intersection_pixels_constant_vs_raymarch_relative_rmse", cut_rmse_constant, kTolerance);
    t.metric_at_least("intersection_pixels", double(cut_pixels), 2000);
    // The transmittance does not depend on the compositing order: the coverage (alpha) agrees
    // to float rounding (measured 7e-7).
    t.metric_at_most("rim_fade_vs_raymarch_alpha_rmse", coverage_rmse, 1e-4);
    // The renderer against its own model ("over" of the marcher's chords, by centre depth):
    // what is left once the mixing-versus-over difference is taken out (measured 2e-6).
    t.metric_at_most("rim_fade_vs_cpu_over_relative_rmse", rmse_vs_over, 1e-4);
    t.metric_at_most("constant_vs_cpu_over_relative_rmse", rmse_constant_vs_over, 1e-4);
    t.metric_at_least("info_over_vs_raymarch_relative_rmse", model_gap, 0.0);
    // Discriminating: the same comparison fails clearly without the spherical clipping
    // (measured: PLANAR 12.1 % over the image and 18.2 % over the intersection pixels; the
    // host depth left out 69 % and 97 %). SPHERICAL's paper rays (parallel to z, discs
    // shifted towards the screen centre) are reported only (measured 27.6 %).
    t.metric_at_least("planar_vs_raymarch_relative_rmse", rmse_planar, 2 * kTolerance);
    t.metric_at_least("no_host_geometry_vs_raymarch_relative_rmse", rmse_no_geometry, 2 * kTolerance);
    t.metric_at_least("intersection_pixels_planar_vs_raymarch_relative_rmse", cut_rmse_planar, 2 * kTolerance);
    t.metric_at_least("intersection_pixels_no_host_geometry_vs_raymarch_relative_rmse", cut_rmse_no_geometry,
                      2 * kTolerance);
    t.metric_at_least("info_paper_rays_vs_raymarch_relative_rmse", rmse_paper, 0.0);
    // On failure: NAME.actual/expected/diff.png (diff: 10 |rendered - reference|).
    const auto write_images = [&t](const char* name, const tools::Image& actual, const tools::Image& expected) {
        tools::Image diff(kWidth, kHeight);
        for (size_t i = 0; i < diff.rgba.size(); ++i)
            diff.rgba[i] = i % 4 == 3 ? 1.0f : 10.0f * std::fabs(actual.rgba[i] - expected.rgba[i]);
        for (const std::string& path : write_failure_images(t.artifact_path(name), actual, expected, diff, 4.0f))
            std::printf("    wrote %s\n", path.c_str());
    };
    if (rmse > kTolerance) write_images("rim_fade", rendered, rim.marched);
    if (rmse_constant > kTolerance) write_images("constant", rendered_constant, constant.marched);

    t.keep_for_cross_backend("rim_fade", rendered, 4, kCrossBackendTolerance, 0.0);
    t.keep_for_cross_backend("constant", rendered_constant, 4, kCrossBackendTolerance, 0.0);
    t.keep_for_cross_backend("planar", planar, 4, kCrossBackendTolerance, 0.0);
    t.check_ok(opal_particle_renderer_destroy(renderer), "opal_particle_renderer_destroy");

    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("  particle_raymarch[%s]: %zu particles, r %.2f:1, %u cut by ground, %u by box, %u overlapping pairs "
                "(%u smoke/dust)\n"
                "    relative RMSE vs ray march: rim fade %.4f, constant %.4f (tolerance %.2f); alpha RMSE %.2e\n"
                "    vs CPU over of the same chords: rim fade %.2e, constant %.2e; over vs march %.4f; "
                "march 0.04 vs 0.01 %.6f\n"
                "    discriminating: planar %.4f, no host geometry %.4f; paper rays %.4f\n"
                "    over the %zu intersection pixels: rim fade %.4f, constant %.4f, planar %.4f, "
                "no host geometry %.4f\n"
                "    CPU references %.2f s, whole case %.2f s\n",
                t.backend_name().c_str(), scene.particles.size(), stats.radius_ratio, stats.cut_by_ground,
                stats.cut_by_box, stats.overlapping_pairs, stats.mixed_albedo_pairs, rmse, rmse_constant, kTolerance,
                coverage_rmse, rmse_vs_over, rmse_constant_vs_over, model_gap, convergence, rmse_planar,
                rmse_no_geometry, rmse_paper, cut_pixels, cut_rmse, cut_rmse_constant, cut_rmse_planar,
                cut_rmse_no_geometry, cpu_seconds, seconds);
}

}  // namespace

OPAL_CTS_TEST(particle_raymarch_reference, "particle_render.raymarch_reference",
              "160 lit smoke/dust particles (r 0.15..0.9) cut by a host ground plane and box (host depth only), "
              "256x192 RGBA32F, SPHERICAL_PERSPECTIVE: vs an independent CPU ray march of the particles' media "
              "(RIM_FADE and CONSTANT) relative RGB RMSE <= 3 % (also over the intersection pixels); PLANAR and "
              "no host depth fail it (>= 6 %); GL vs Vulkan <= 2/255") {
    raymarch_case(t);
}

}  // namespace opal::cts
