#pragma once
// The ground-truth renderer: a CPU ray tracer over the triangles and camera of an
// ag::scene::Scene. It is the oracle the screen-space effects are measured against
// (SSAO: ambient occlusion; SSR: mirror and glossy reflection; depth of field: thin-lens
// accumulation; FXAA/sharpen: a 16x supersampled image). It lives with the tests and the
// benchmark, never in the engine library.
//
// Geometry. All scene triangles go into one bounding volume hierarchy built with the binned
// surface area heuristic (16 bins on each axis, Wald 2007 "On fast construction of SAH-based
// bounding volume hierarchies"); rays meet triangles by Moller-Trumbore (1997) in double
// precision. Surfaces are two-sided: normals are turned to face the incoming ray.
//
// Camera (scene::Camera). Pinhole at the origin of world_from_camera (column-major; its
// columns are normalised, so a uniform or per-axis scale is ignored; a shear beyond float
// noise or a mirrored frame is an error), looking down -Z with +Y up. tan(yfov/2) spans half the
// image height and aspect * tan(yfov/2) half its width (aspect 0: width/height). Pixel (x, y) is
// the ray through (x + 0.5, y + 0.5); image row 0 is the top. Primary rays keep only hits whose
// planar depth lies in [znear, zfar] (zfar absent: infinite), as a rasteriser clips.
// Secondary rays (AO, reflection) are not clipped.
//
// Outputs: ag::Image, row 0 at the top.
//   depth     1 channel: planar view-space depth in metres (distance along -Z, not along
//             the ray); kSkyDepth = 1e10 where nothing is hit (Blender's convention).
//   normal    3 channels: the shading normal in view space, unit length, facing the camera;
//             (0, 0, 0) for the sky.
//   material  1 channel: Mesh::material of the hit; -1 for the sky.
//   position  4 channels: view-space position in metres, w = 1 for a hit, 0 (all zero) sky.
//   color     4 channels: the shading model below, alpha = 1 for a hit, 0 for the sky.
//
// The shading model (shared by the pinhole colour, the reflections, the thin-lens and the
// supersampled images; the G-buffer's scene.color approximates it). It is Lambertian and
// view-independent, so the radiance of a point is the same from every lens position and
// for every reflected ray, which is what makes the DoF and SSR comparisons meaningful:
//
//     L = emissive + albedo * (ambient + sum over lights of E_i * max(0, n . l_i) / pi)
//
//   albedo   = base_color.rgb * base colour texture
//   emissive = Material::emissive * emissive texture
//   ambient  = Scene::ambient (a uniform radiance, so a Lambertian surface returns albedo
//              times it) times the material's occlusion texture, 1 + strength * (ao - 1)
//              (no geometric occlusion: the SSAO node applies AO itself)
//   n        = the shading normal (interpolated vertex normals; the geometric normal where
//              the mesh has none), facing the incoming ray, bent by the normal texture in
//              the frame (t, w * cross(n, t), n) of the interpolated tangent made
//              orthogonal to n, the frame turned with n on a back face (as gbuffer.frag)
//   Textures are sampled through their glTF sampler at their TEXCOORD set and
//   KHR_texture_transform (texture_sampler.h); primary rays pass their pixel footprint,
//   other rays sample level 0. metallic and roughness take the metallic-roughness texture
//   (blue, green). Alpha MASK materials are cut away where alpha < cutoff (rays pass
//   through); BLEND is opaque, as the G-buffer draws it.
//   E_i, l_i (KHR_lights_punctual): directional: E = color * intensity (lux), l = -direction;
//            point: E = color * intensity / d^2 (candela), windowed by
//            clamp(1 - (d/range)^4, 0, 1)^2 when range is set; spot: a point light times
//            clamp((cos_angle - cos(outer)) / (cos(inner) - cos(outer)), 0, 1)^2.
//   No shadows, no specular term; metallic is ignored by the shading, and
//   a scene with no lights gets no direct term (the glTF loader adds the default light).
//   A ray that hits nothing returns RenderOptions::sky_radiance (default black).
//
// Determinism. Every pixel draws its random numbers from its own generator, seeded from
// (x, y, RenderOptions::seed, the output kind), so an image does not depend on the thread
// count or the tile order. Sample sets are jittered-stratified (a floor(sqrt(N))^2 grid,
// any remainder plain random), mapped to discs by Shirley & Chiu's concentric map (1997).
//
// Bad input (indices out of range, NaN/Inf positions, a missing material or texture, zero
// sizes or sample counts, non-positive lens values) throws std::invalid_argument naming
// the element.
#include "engine/io/image.h"
#include "engine/scene/scene.h"
#include "support/texture_sampler.h"

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

namespace ag::rt {

// Planar depth written where a primary ray hits nothing (Blender's convention, DESIGN.md).
inline constexpr float kSkyDepth = 1e10f;
inline constexpr uint32_t kNoTriangle = ~0u;

struct Vec3d {
    double x = 0, y = 0, z = 0;
    double operator[](int i) const { return i == 0 ? x : i == 1 ? y : z; }
};

struct Ray {
    Vec3d origin;
    Vec3d dir; // unit length, so t is a distance in metres
    double tmin = 0.0;
    double tmax = std::numeric_limits<double>::infinity();
    uint32_t ignore = kNoTriangle; // a triangle the ray starts on (secondary rays)
};

struct Hit {
    double t = 0.0;
    uint32_t triangle = kNoTriangle; // index into the tracer's flattened triangle list
    double u = 0.0, v = 0.0;         // barycentrics of vertex 1 and vertex 2
};

// What a hit looks like to shading, all in world space.
struct Surface {
    Vec3d position;
    Vec3d geometric_normal; // unit, facing the incoming ray
    Vec3d shading_normal;   // unit, on the same side as geometric_normal
    double uv[2] = {0, 0};
    int material = -1;
    uint32_t triangle = kNoTriangle;
    Vec3d albedo;   // base colour times its texture
    Vec3d emissive; // emissive times its texture
    double roughness = 0.5;
    double metallic = 0.0;
    double occlusion = 1.0; // the material's occlusion texture, by its strength (ambient only)
    double alpha = 1.0;     // base colour alpha times its texture's
    // TEXCOORD_0 and _1 at the hit and their change over one pixel step in x and y (zero
    // where no neighbouring rays were given: textures then sample level 0).
    double uv1[2] = {0, 0};
    double duv_dx[2][2] = {{0, 0}, {0, 0}}, duv_dy[2][2] = {{0, 0}, {0, 0}};
};

struct BvhStats {
    size_t triangles = 0, nodes = 0, leaves = 0, max_depth = 0, max_leaf_size = 0;
};

// A splitmix64 stream (Steele et al. 2014): small, fast, and good enough for Monte Carlo.
class Rng {
  public:
    Rng(uint32_t x, uint32_t y, uint64_t seed, uint64_t stream);
    uint64_t next();
    double uniform(); // [0, 1), 53 bits

  private:
    uint64_t state_;
};

class Tracer {
  public:
    // Builds the BVH over every triangle of every mesh. The scene must outlive the tracer
    // (materials, textures and lights are read from it while shading).
    explicit Tracer(const scene::Scene& scene);
    explicit Tracer(const scene::Scene&& scene) = delete; // would dangle

    std::optional<Hit> intersect(const Ray& ray) const;
    // Every triangle, no BVH: the check of the BVH.
    std::optional<Hit> intersect_brute_force(const Ray& ray) const;
    // Any hit in (tmin, tmax), for shadow/occlusion rays.
    bool occluded(const Ray& ray) const;

    // ray_dx, ray_dy: the rays through the next pixel in x and in y, for the texture
    // footprint (ray differentials by finite differences, as a rasteriser's 2x2 quads take
    // them; Igehy 1999, "Tracing Ray Differentials"): where they cross the hit triangle's
    // plane gives the uv change. Absent: level 0.
    Surface surface(const Ray& ray, const Hit& hit, const Ray* ray_dx = nullptr,
                    const Ray* ray_dy = nullptr) const;
    // The shading model above (radiance leaving the surface, any direction).
    Vec3d shade(const Surface& s) const;
    // Radiance along a ray: shade() of what it hits, or `sky`.
    Vec3d trace_radiance(const Ray& ray, const Vec3d& sky, bool* hit = nullptr,
                         double* distance = nullptr) const;

    // Fraction of `samples` cosine-weighted directions around the shading normal that hit
    // nothing within radius_m (1 = open).
    double ambient_occlusion(const Surface& s, double radius_m, uint32_t samples, Rng& rng) const;

    struct Reflection {
        Vec3d radiance;              // mean over the valid reflected rays (sky where they miss)
        double hit_fraction = 0;     // of the valid rays, the share that hit geometry
        double distance = kSkyDepth; // mean hit distance of those that hit; kSkyDepth if none
        uint32_t valid = 0;          // reflected rays above the surface
    };
    // The mirror direction of `view_dir` (the incoming ray's direction) about the shading
    // normal. A mirror direction below the geometric surface (possible with interpolated
    // normals) is no reflection: valid = 0.
    Reflection mirror_reflection(const Surface& s, const Vec3d& view_dir, const Vec3d& sky) const;
    // Glossy: microfacet normals h drawn from the GGX distribution with pdf D(h) (n.h)
    // (Walter et al. 2007), alpha = roughness^2 (glTF's perceptual roughness), the view ray
    // reflected about each h; the result is the plain mean of the radiance along the
    // reflected rays (no Fresnel, no masking, no BRDF weight: the pre-filtered reflection an
    // SSR with roughness blur approximates). Rays below the geometric surface or with
    // v.h <= 0 are dropped from the mean.
    Reflection glossy_reflection(const Surface& s, const Vec3d& view_dir, double roughness,
                                 uint32_t samples, const Vec3d& sky, Rng& rng) const;

    BvhStats stats() const;
    size_t triangle_count() const { return tris_.size(); }

  private:
    struct Triangle {
        Vec3d v0, e1, e2; // v1 = v0 + e1, v2 = v0 + e2
        uint32_t mesh = 0, first_index = 0;
    };
    struct Node {
        double lo[3], hi[3];
        uint32_t first = 0; // leaf: first entry in order_; inner: the right child
        uint32_t count = 0; // 0 for an inner node, whose left child is the next node
    };
    bool hit_triangle(uint32_t tri, const Ray& ray, double tmax, Hit& out) const;
    template <bool AnyHit> bool traverse(const Ray& ray, Hit& out) const;
    uint32_t build(uint32_t begin, uint32_t end, std::vector<std::array<double, 3>>& centroids,
                   std::vector<std::array<double, 6>>& bounds, size_t depth);
    // RGBA of texture slot `ref` at the surface's uv (its set and transform), through the
    // texture's sampler (texture_sampler.h); `fallback` where the slot has no texture.
    std::array<double, 4> sample_texture(const scene::TextureRef& ref, const Surface& s,
                                         std::array<double, 4> fallback) const;
    // Alpha MASK: whether the hit is cut away (base colour alpha below the cutoff, sampled at
    // level 0 through the magnification filter: a hit has no footprint before shading).
    bool masked(uint32_t triangle, double u, double v) const;
    void texcoords(const scene::Mesh& mesh, uint32_t first_index, double u, double v, double uv0[2],
                   double uv1[2]) const;

    const scene::Scene* scene_;
    std::vector<Triangle> tris_;
    std::vector<TextureSampler> samplers_; // one per scene texture
    std::vector<uint32_t> order_;          // triangle indices in leaf order
    std::vector<Node> nodes_;
    size_t max_depth_ = 0;
};

// The camera as the tracer uses it, in double precision.
struct CameraModel {
    Vec3d eye;
    Vec3d right, up, back; // world-space camera axes (+X, +Y, +Z); the view is along -back
    Vec3d inverse_rows[3]; // rows of the inverse of [right up back]: world to view
    double tan_half_y = 0, tan_half_x = 0;
    double znear = 0, zfar = std::numeric_limits<double>::infinity();
    uint32_t width = 0, height = 0;

    CameraModel(const scene::Camera& camera, uint32_t width, uint32_t height);
    // Camera-space direction through image point (px, py) (pixel units, row 0 at the top),
    // with z = -1: its x, y are the tangents of the angles off the axis.
    Vec3d camera_direction(double px, double py) const;
    Vec3d to_world_direction(const Vec3d& camera_dir) const;
    Vec3d to_view_point(const Vec3d& world) const;
    Vec3d to_view_direction(const Vec3d& world_dir) const;
    // The pinhole ray through the centre of pixel (x, y), clipped to [znear, zfar].
    Ray primary_ray(double px, double py) const;
    double pixels_per_tangent() const { return 0.5 * height / tan_half_y; }
};

struct RenderOptions {
    uint32_t width = 64, height = 64;
    unsigned threads = 2; // 0: std::thread::hardware_concurrency()
    uint64_t seed = 1;
    uint32_t tile_px = 16;
    std::array<float, 3> sky_radiance = {0, 0, 0};
};

struct PrimaryImages {
    Image depth, normal, material, position, color; // see the header comment
    Image pbr; // 2 channels: roughness, metallic after their texture (0, 0 for the sky)
};
PrimaryImages render_primary(const Tracer& tracer, const scene::Camera& camera,
                             const RenderOptions& options);

struct AoSettings {
    double radius_m = 1.0;
    uint32_t samples = 256;
};
// 1 channel: AO at the primary hit of each pixel centre (1 = open); 1 for the sky.
Image render_ao(const Tracer& tracer, const scene::Camera& camera, const RenderOptions& options,
                const AoSettings& ao);

struct ReflectionSettings {
    bool glossy = false;
    uint32_t samples = 64;           // glossy only
    std::optional<double> roughness; // glossy only; absent: each hit's material roughness
};
struct ReflectionImages {
    // rgb: reflected radiance at each pixel's primary hit; a: the hit mask (mirror: 1 where
    // the reflected ray hits geometry; glossy: the fraction of reflected rays that do).
    // Where the primary ray or its reflection finds no valid reflection: rgb 0, a 0.
    Image radiance;
    // 1 channel: distance along the reflected ray to its hit (glossy: the mean over the rays
    // that hit), kSkyDepth where none hit.
    Image distance;
};
ReflectionImages render_reflection(const Tracer& tracer, const scene::Camera& camera,
                                   const RenderOptions& options,
                                   const ReflectionSettings& settings);

// The thin lens. Absent values come from the scene camera; a value absent from both is an
// error. Aperture diameter = focal_length / f_stop; the lens is a disc in the camera's
// z = 0 plane, the plane of sharp focus is planar depth focus_distance_m. The field of view
// stays yfov (the lens samples pass through the pinhole image's focus-plane point), so the
// circle of confusion of a point at planar depth z is, in pixels,
//     aperture_m * |1/focus_distance_m - 1/z| * pixels_per_tangent
// which is the thin-lens CoC focal*aperture*|z - focus|/(z*(focus - focal)) on a sensor
// whose width over the image distance focal*focus/(focus - focal) equals 2 tan(xfov/2).
struct ThinLensSettings {
    uint32_t samples = 256; // lens samples per pixel (through the pixel centre)
    std::optional<double> focal_length_mm, f_stop, focus_distance_m;
};
struct ThinLens {
    double focal_length_mm = 0, f_stop = 0, focus_distance_m = 0;
    double aperture_m() const { return focal_length_mm * 1e-3 / f_stop; }
};
ThinLens resolve_lens(const scene::Camera& camera, const ThinLensSettings& settings);
double coc_diameter_px(const ThinLens& lens, const CameraModel& camera, double depth_m);
// rgba: rgb the mean radiance over the lens samples, a the fraction that hit geometry.
Image render_thin_lens(const Tracer& tracer, const scene::Camera& camera,
                       const RenderOptions& options, const ThinLensSettings& settings);

// Supersampled pinhole image, box filter over each pixel: samples_per_axis^2 samples on a
// sheared grid, sample (i, j) at ((n i + j + 0.5) / n^2, (n j + i + 0.5) / n^2) of the pixel:
// an n x n stratification whose n^2 x and n^2 y coordinates are all distinct (an n-rooks
// lattice, the deterministic core of Kensler's correlated multi-jittering, 2013), so near-
// horizontal and near-vertical edges get n^2 + 1 coverage levels. Default 4: 16 samples.
// rgba: rgb the mean radiance, a the coverage by geometry.
Image render_supersampled(const Tracer& tracer, const scene::Camera& camera,
                          const RenderOptions& options, uint32_t samples_per_axis = 4);

} // namespace ag::rt
