// The ground-truth ray tracer (see raytracer.h for the conventions and the shading model).
#include "support/raytracer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <string>
#include <thread>

namespace ag::rt {
namespace {

constexpr double kPi = std::numbers::pi;

Vec3d operator+(const Vec3d& a, const Vec3d& b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
Vec3d operator-(const Vec3d& a, const Vec3d& b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
Vec3d operator-(const Vec3d& a) {
    return {-a.x, -a.y, -a.z};
}
Vec3d operator*(const Vec3d& a, double s) {
    return {a.x * s, a.y * s, a.z * s};
}
Vec3d mul(const Vec3d& a, const Vec3d& b) {
    return {a.x * b.x, a.y * b.y, a.z * b.z};
}
double dot(const Vec3d& a, const Vec3d& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
Vec3d cross(const Vec3d& a, const Vec3d& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double length(const Vec3d& a) {
    return std::sqrt(dot(a, a));
}
Vec3d normalize(const Vec3d& a) {
    return a * (1.0 / length(a));
}
Vec3d to_d(const scene::Vec3& v) {
    return {v[0], v[1], v[2]};
}
bool finite(const Vec3d& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
double max_abs(const Vec3d& v) {
    return std::max({std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)});
}

[[noreturn]] void fail(const std::string& what) {
    throw std::invalid_argument("raytracer: " + what);
}

// Orthonormal basis around a unit normal (Duff et al. 2017, "Building an orthonormal basis,
// revisited").
void basis(const Vec3d& n, Vec3d& t, Vec3d& b) {
    const double sign = std::copysign(1.0, n.z);
    const double a = -1.0 / (sign + n.z);
    const double c = n.x * n.y * a;
    t = {1.0 + sign * n.x * n.x * a, sign * c, -sign * n.x};
    b = {c, sign + n.y * n.y * a, -n.y};
}

// The k-th of n stratified 2D samples: a jittered floor(sqrt(n))^2 grid, then random ones.
void stratified(uint32_t k, uint32_t n, Rng& rng, double& u1, double& u2) {
    uint32_t m = uint32_t(std::sqrt(double(n)));
    while ((m + 1) * (m + 1) <= n)
        ++m;
    while (m * m > n)
        --m;
    if (k < m * m) {
        u1 = ((k % m) + rng.uniform()) / m;
        u2 = ((k / m) + rng.uniform()) / m;
    } else {
        u1 = rng.uniform();
        u2 = rng.uniform();
    }
}

// Shirley & Chiu's concentric map of the unit square onto the unit disc (area preserving).
void concentric_disc(double u1, double u2, double& x, double& y) {
    const double a = 2.0 * u1 - 1.0, b = 2.0 * u2 - 1.0;
    if (a == 0.0 && b == 0.0) {
        x = y = 0.0;
        return;
    }
    double r, phi;
    if (std::fabs(a) > std::fabs(b)) {
        r = a;
        phi = (kPi / 4.0) * (b / a);
    } else {
        r = b;
        phi = kPi / 2.0 - (kPi / 4.0) * (a / b);
    }
    x = r * std::cos(phi);
    y = r * std::sin(phi);
}

// Secondary rays start this far off the surface (along the geometric normal) and ignore
// the triangle they start on. Double-precision hit points are good to ~1e-16 relative, so
// 1e-9 relative clears neighbouring coplanar triangles while staying far below any AO
// radius or feature size.
Vec3d offset_origin(const Surface& s) {
    return s.position + s.geometric_normal * (1e-9 * (1.0 + max_abs(s.position)));
}

double area(const double lo[3], const double hi[3]) {
    const double dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
    return 2.0 * (dx * dy + dy * dz + dz * dx);
}

} // namespace

// ---- Rng -------------------------------------------------------------------------------

namespace {
uint64_t mix64(uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}
} // namespace

Rng::Rng(uint32_t x, uint32_t y, uint64_t seed, uint64_t stream) {
    state_ = mix64(mix64(mix64(seed) ^ (uint64_t(x) << 32 | y)) ^ stream);
}
uint64_t Rng::next() {
    state_ += 0x9e3779b97f4a7c15ull;
    return mix64(state_);
}
double Rng::uniform() {
    return double(next() >> 11) * 0x1.0p-53;
}

// ---- Tracer: construction --------------------------------------------------------------

Tracer::Tracer(const scene::Scene& scene) : scene_(&scene) {
    if (scene.materials.empty() && !scene.meshes.empty())
        fail("scene '" + scene.name + "' has meshes but no materials");
    for (size_t t = 0; t < scene.textures.size(); ++t) {
        const auto& tex = scene.textures[t];
        if (tex.width == 0 || tex.height == 0 ||
            tex.rgba.size() != size_t(tex.width) * tex.height * 4)
            fail("texture " + std::to_string(t) + " has " + std::to_string(tex.rgba.size()) +
                 " floats for " + std::to_string(tex.width) + "x" + std::to_string(tex.height) +
                 " RGBA texels");
    }
    auto check_texture = [&](const scene::TextureRef& ref, size_t m, const char* what) {
        const int index = ref.texture;
        if (ref.texcoord != 0 && ref.texcoord != 1)
            fail("material " + std::to_string(m) + " " + what + " uses TEXCOORD_" +
                 std::to_string(ref.texcoord));
        if (index < -1 || index >= int(scene.textures.size()))
            fail("material " + std::to_string(m) + " ('" + scene.materials[m].name + "') " + what +
                 " " + std::to_string(index) + " is out of range (" +
                 std::to_string(scene.textures.size()) + " textures)");
    };
    for (size_t m = 0; m < scene.materials.size(); ++m) {
        const auto& mat = scene.materials[m];
        check_texture(mat.base_color_texture, m, "base_color_texture");
        check_texture(mat.metallic_roughness_texture, m, "metallic_roughness_texture");
        check_texture(mat.emissive_texture, m, "emissive_texture");
        check_texture(mat.normal_texture, m, "normal_texture");
        check_texture(mat.occlusion_texture, m, "occlusion_texture");
    }
    for (const scene::Texture& t : scene.textures)
        samplers_.emplace_back(t);
    for (size_t l = 0; l < scene.lights.size(); ++l) {
        const auto& light = scene.lights[l];
        if (!finite(to_d(light.color)) || !std::isfinite(light.intensity) ||
            !finite(to_d(light.position)) || !finite(to_d(light.direction)))
            fail("light " + std::to_string(l) + " has a non-finite value");
        if (light.type != scene::Light::Type::Point && length(to_d(light.direction)) == 0.0)
            fail("light " + std::to_string(l) + " has a zero direction");
    }

    for (size_t mi = 0; mi < scene.meshes.size(); ++mi) {
        const auto& mesh = scene.meshes[mi];
        const std::string name = "mesh " + std::to_string(mi) + " ('" + mesh.name + "')";
        if (mesh.material < 0 || mesh.material >= int(scene.materials.size()))
            fail(name + " material " + std::to_string(mesh.material) + " is out of range (" +
                 std::to_string(scene.materials.size()) + " materials)");
        if (mesh.indices.size() % 3 != 0)
            fail(name + " has " + std::to_string(mesh.indices.size()) +
                 " indices, not a multiple of 3");
        if (!mesh.normals.empty() && mesh.normals.size() != mesh.positions.size())
            fail(name + " has " + std::to_string(mesh.normals.size()) + " normals for " +
                 std::to_string(mesh.positions.size()) + " positions");
        if (!mesh.uvs.empty() && mesh.uvs.size() != mesh.positions.size())
            fail(name + " has " + std::to_string(mesh.uvs.size()) + " uvs for " +
                 std::to_string(mesh.positions.size()) + " positions");
        for (size_t v = 0; v < mesh.positions.size(); ++v) {
            if (!finite(to_d(mesh.positions[v])))
                fail(name + " position " + std::to_string(v) + " is not finite");
            if (!mesh.normals.empty() && !finite(to_d(mesh.normals[v])))
                fail(name + " normal " + std::to_string(v) + " is not finite");
            if (!mesh.uvs.empty() &&
                !(std::isfinite(mesh.uvs[v][0]) && std::isfinite(mesh.uvs[v][1])))
                fail(name + " uv " + std::to_string(v) + " is not finite");
        }
        for (size_t i = 0; i < mesh.indices.size(); ++i)
            if (mesh.indices[i] >= mesh.positions.size())
                fail(name + " index " + std::to_string(i) + " = " +
                     std::to_string(mesh.indices[i]) + " is out of range (" +
                     std::to_string(mesh.positions.size()) + " positions)");
        for (size_t i = 0; i < mesh.indices.size(); i += 3) {
            Triangle t;
            t.v0 = to_d(mesh.positions[mesh.indices[i]]);
            t.e1 = to_d(mesh.positions[mesh.indices[i + 1]]) - t.v0;
            t.e2 = to_d(mesh.positions[mesh.indices[i + 2]]) - t.v0;
            t.mesh = uint32_t(mi);
            t.first_index = uint32_t(i);
            tris_.push_back(t);
        }
    }

    std::vector<std::array<double, 3>> centroids(tris_.size());
    std::vector<std::array<double, 6>> bounds(tris_.size());
    for (size_t i = 0; i < tris_.size(); ++i) {
        const Vec3d p[3] = {tris_[i].v0, tris_[i].v0 + tris_[i].e1, tris_[i].v0 + tris_[i].e2};
        for (int a = 0; a < 3; ++a) {
            bounds[i][a] = std::min({p[0][a], p[1][a], p[2][a]});
            bounds[i][3 + a] = std::max({p[0][a], p[1][a], p[2][a]});
            centroids[i][a] = 0.5 * (bounds[i][a] + bounds[i][3 + a]);
        }
    }
    order_.resize(tris_.size());
    for (size_t i = 0; i < order_.size(); ++i)
        order_[i] = uint32_t(i);
    if (!tris_.empty()) build(0, uint32_t(tris_.size()), centroids, bounds, 1);
}

// Binned SAH (Wald 2007): 16 bins on each axis of the centroid bounds; cost of a split =
// 1 (one traversal step, in units of a triangle test) + (A_left N_left + A_right N_right)
// / A_node, against N for a leaf.
uint32_t Tracer::build(uint32_t begin, uint32_t end, std::vector<std::array<double, 3>>& centroids,
                       std::vector<std::array<double, 6>>& bounds, size_t depth) {
    constexpr int kBins = 16;
    constexpr uint32_t kMaxLeaf = 16;
    constexpr size_t kMaxDepth = 100; // the traversal stack holds 128
    max_depth_ = std::max(max_depth_, depth);
    const uint32_t index = uint32_t(nodes_.size());
    nodes_.emplace_back();
    Node node;
    double clo[3], chi[3];
    for (int a = 0; a < 3; ++a) {
        node.lo[a] = clo[a] = std::numeric_limits<double>::infinity();
        node.hi[a] = chi[a] = -std::numeric_limits<double>::infinity();
    }
    for (uint32_t i = begin; i < end; ++i) {
        const auto& b = bounds[order_[i]];
        const auto& c = centroids[order_[i]];
        for (int a = 0; a < 3; ++a) {
            node.lo[a] = std::min(node.lo[a], b[a]);
            node.hi[a] = std::max(node.hi[a], b[3 + a]);
            clo[a] = std::min(clo[a], c[a]);
            chi[a] = std::max(chi[a], c[a]);
        }
    }
    const uint32_t count = end - begin;
    auto make_leaf = [&] {
        node.first = begin;
        node.count = count;
        nodes_[index] = node;
        return index;
    };
    if (count <= 2 || depth >= kMaxDepth) return make_leaf();

    const double parent_area = std::max(area(node.lo, node.hi), 1e-300);
    double best_cost = std::numeric_limits<double>::infinity();
    int best_axis = -1, best_split = 0;
    for (int a = 0; a < 3; ++a) {
        const double extent = chi[a] - clo[a];
        if (!(extent > 0.0)) continue;
        uint32_t n[kBins] = {};
        double blo[kBins][3], bhi[kBins][3];
        for (int k = 0; k < kBins; ++k)
            for (int c = 0; c < 3; ++c) {
                blo[k][c] = std::numeric_limits<double>::infinity();
                bhi[k][c] = -std::numeric_limits<double>::infinity();
            }
        for (uint32_t i = begin; i < end; ++i) {
            const uint32_t t = order_[i];
            const int k = std::min(kBins - 1, int((centroids[t][a] - clo[a]) / extent * kBins));
            ++n[k];
            for (int c = 0; c < 3; ++c) {
                blo[k][c] = std::min(blo[k][c], bounds[t][c]);
                bhi[k][c] = std::max(bhi[k][c], bounds[t][3 + c]);
            }
        }
        // Sweep from the right to get each right-hand side's area and count.
        double right_area[kBins] = {};
        uint32_t right_n[kBins] = {};
        double lo[3], hi[3];
        for (int c = 0; c < 3; ++c) {
            lo[c] = std::numeric_limits<double>::infinity();
            hi[c] = -std::numeric_limits<double>::infinity();
        }
        uint32_t acc = 0;
        for (int k = kBins - 1; k > 0; --k) {
            acc += n[k];
            for (int c = 0; c < 3; ++c) {
                lo[c] = std::min(lo[c], blo[k][c]);
                hi[c] = std::max(hi[c], bhi[k][c]);
            }
            right_n[k] = acc;
            right_area[k] = acc ? area(lo, hi) : 0.0;
        }
        for (int c = 0; c < 3; ++c) {
            lo[c] = std::numeric_limits<double>::infinity();
            hi[c] = -std::numeric_limits<double>::infinity();
        }
        acc = 0;
        for (int k = 0; k < kBins - 1; ++k) {
            acc += n[k];
            for (int c = 0; c < 3; ++c) {
                lo[c] = std::min(lo[c], blo[k][c]);
                hi[c] = std::max(hi[c], bhi[k][c]);
            }
            if (acc == 0 || right_n[k + 1] == 0) continue;
            const double cost =
                1.0 + (area(lo, hi) * acc + right_area[k + 1] * right_n[k + 1]) / parent_area;
            if (cost < best_cost) {
                best_cost = cost;
                best_axis = a;
                best_split = k;
            }
        }
    }
    // All centroids in one point: no plane separates them.
    if (best_axis < 0) return make_leaf();
    if (best_cost >= double(count) && count <= kMaxLeaf) return make_leaf();

    const int a = best_axis;
    const double extent = chi[a] - clo[a];
    uint32_t* mid = std::partition(order_.data() + begin, order_.data() + end, [&](uint32_t t) {
        return std::min(kBins - 1, int((centroids[t][a] - clo[a]) / extent * kBins)) <= best_split;
    });
    uint32_t split = uint32_t(mid - order_.data());
    if (split == begin || split == end) { // cannot happen with the bins above; be safe
        split = begin + count / 2;
        std::nth_element(order_.data() + begin, order_.data() + split, order_.data() + end,
                         [&](uint32_t x, uint32_t y) { return centroids[x][a] < centroids[y][a]; });
    }
    node.count = 0;
    nodes_[index] = node;
    build(begin, split, centroids, bounds, depth + 1); // left child = index + 1
    const uint32_t right = build(split, end, centroids, bounds, depth + 1);
    nodes_[index].first = right;
    return index;
}

// ---- Tracer: intersection --------------------------------------------------------------

// Moller-Trumbore in double. Barycentric bounds get 1e-10 of slack so a ray through a shared
// edge cannot fall between the two triangles (double rounding is ~1e-16 relative; the slack
// widens a triangle by 1e-10 of its size, invisible at any image resolution).
bool Tracer::hit_triangle(uint32_t index, const Ray& ray, double tmax, Hit& out) const {
    constexpr double kSlack = 1e-10;
    if (index == ray.ignore) return false;
    const Triangle& tri = tris_[index];
    const Vec3d p = cross(ray.dir, tri.e2);
    const double det = dot(tri.e1, p);
    if (det == 0.0 || !std::isfinite(det)) return false; // parallel or degenerate
    const double inv = 1.0 / det;
    const Vec3d s = ray.origin - tri.v0;
    const double u = dot(s, p) * inv;
    if (u < -kSlack || u > 1.0 + kSlack) return false;
    const Vec3d q = cross(s, tri.e1);
    const double v = dot(ray.dir, q) * inv;
    if (v < -kSlack || u + v > 1.0 + kSlack) return false;
    const double t = dot(tri.e2, q) * inv;
    if (!(t > ray.tmin && t < tmax)) return false;
    if (masked(index, u, v)) return false;
    out.t = t;
    out.triangle = index;
    out.u = u;
    out.v = v;
    return true;
}

template <bool AnyHit> bool Tracer::traverse(const Ray& ray, Hit& out) const {
    if (nodes_.empty()) return false;
    // A zero direction component becomes a huge finite inverse, so 0 * inf never makes NaN.
    double inv[3], org[3];
    for (int a = 0; a < 3; ++a) {
        const double d = ray.dir[a];
        inv[a] = 1.0 / (std::fabs(d) > 1e-300 ? d : std::copysign(1e-300, d));
        org[a] = ray.origin[a];
    }
    double tmax = ray.tmax;
    // Entry distance of a box, or +inf on a miss. The exit is widened by a few ulps so a ray
    // grazing a box face (a flat plane's box) is not lost to rounding (Ize 2013).
    auto box = [&](const Node& n) {
        double t0 = ray.tmin, t1 = tmax;
        for (int a = 0; a < 3; ++a) {
            double ta = (n.lo[a] - org[a]) * inv[a], tb = (n.hi[a] - org[a]) * inv[a];
            if (ta > tb) std::swap(ta, tb);
            t0 = std::max(t0, ta);
            t1 = std::min(t1, tb * (1.0 + 1e-12));
        }
        return t0 <= t1 ? t0 : std::numeric_limits<double>::infinity();
    };
    bool found = false;
    uint32_t stack[128];
    int sp = 0;
    uint32_t current = 0;
    if (box(nodes_[0]) == std::numeric_limits<double>::infinity()) return false;
    for (;;) {
        const Node& n = nodes_[current];
        if (n.count > 0) {
            for (uint32_t i = n.first; i < n.first + n.count; ++i) {
                Hit h;
                if (hit_triangle(order_[i], ray, tmax, h)) {
                    found = true;
                    out = h;
                    tmax = h.t;
                    if constexpr (AnyHit) return true;
                }
            }
        } else {
            const uint32_t left = current + 1, right = n.first;
            const double tl = box(nodes_[left]), tr = box(nodes_[right]);
            const bool hl = tl != std::numeric_limits<double>::infinity();
            const bool hr = tr != std::numeric_limits<double>::infinity();
            if (hl && hr) {
                current = tl <= tr ? left : right;
                stack[sp++] = tl <= tr ? right : left;
                continue;
            }
            if (hl || hr) {
                current = hl ? left : right;
                continue;
            }
        }
        // Pop, skipping boxes that now lie beyond the closest hit.
        for (;;) {
            if (sp == 0) return found;
            current = stack[--sp];
            if (box(nodes_[current]) != std::numeric_limits<double>::infinity()) break;
        }
    }
}

std::optional<Hit> Tracer::intersect(const Ray& ray) const {
    Hit h;
    if (traverse<false>(ray, h)) return h;
    return std::nullopt;
}

std::optional<Hit> Tracer::intersect_brute_force(const Ray& ray) const {
    Hit best;
    bool found = false;
    double tmax = ray.tmax;
    for (uint32_t i = 0; i < tris_.size(); ++i) {
        Hit h;
        if (hit_triangle(i, ray, tmax, h)) {
            best = h;
            tmax = h.t;
            found = true;
        }
    }
    if (found) return best;
    return std::nullopt;
}

bool Tracer::occluded(const Ray& ray) const {
    Hit h;
    return traverse<true>(ray, h);
}

BvhStats Tracer::stats() const {
    BvhStats s;
    s.triangles = tris_.size();
    s.nodes = nodes_.size();
    s.max_depth = max_depth_;
    for (const Node& n : nodes_)
        if (n.count > 0) {
            ++s.leaves;
            s.max_leaf_size = std::max<size_t>(s.max_leaf_size, n.count);
        }
    return s;
}

// ---- Tracer: shading -------------------------------------------------------------------

void Tracer::texcoords(const scene::Mesh& mesh, uint32_t first, double u, double v, double uv0[2],
                       double uv1[2]) const {
    const uint32_t i0 = mesh.indices[first], i1 = mesh.indices[first + 1],
                   i2 = mesh.indices[first + 2];
    const double w = 1.0 - u - v;
    for (int c = 0; c < 2; ++c) {
        uv0[c] = mesh.uvs.empty() ? 0.0
                                  : mesh.uvs[i0][size_t(c)] * w + mesh.uvs[i1][size_t(c)] * u +
                                        mesh.uvs[i2][size_t(c)] * v;
        uv1[c] = mesh.uvs1.empty() ? 0.0
                                   : mesh.uvs1[i0][size_t(c)] * w + mesh.uvs1[i1][size_t(c)] * u +
                                         mesh.uvs1[i2][size_t(c)] * v;
    }
}

std::array<double, 4> Tracer::sample_texture(const scene::TextureRef& ref, const Surface& s,
                                             std::array<double, 4> fallback) const {
    if (ref.texture < 0) return fallback;
    const int set = ref.texcoord == 1 ? 1 : 0;
    const double* uv = set ? s.uv1 : s.uv;
    const auto& m = ref.transform;
    // uv' = M (u, v, 1); the footprint by M's 2x2 part.
    auto apply = [&](const double in[2], double out[2], bool translate) {
        out[0] = m[0] * in[0] + m[1] * in[1] + (translate ? m[2] : 0.0);
        out[1] = m[3] * in[0] + m[4] * in[1] + (translate ? m[5] : 0.0);
    };
    double t[2], dx[2], dy[2];
    apply(uv, t, true);
    apply(s.duv_dx[set], dx, false);
    apply(s.duv_dy[set], dy, false);
    return samplers_[size_t(ref.texture)].sample(t, dx, dy);
}

bool Tracer::masked(uint32_t triangle, double u, double v) const {
    const Triangle& tri = tris_[triangle];
    const scene::Mesh& mesh = scene_->meshes[tri.mesh];
    const scene::Material& m = scene_->materials[size_t(mesh.material)];
    if (m.alpha_mode != scene::Material::Alpha::Mask) return false;
    Surface s;
    texcoords(mesh, tri.first_index, u, v, s.uv, s.uv1);
    const double alpha = m.base_color[3] * sample_texture(m.base_color_texture, s, {1, 1, 1, 1})[3];
    return alpha < m.alpha_cutoff;
}

Surface Tracer::surface(const Ray& ray, const Hit& hit, const Ray* ray_dx,
                        const Ray* ray_dy) const {
    const Triangle& tri = tris_[hit.triangle];
    const scene::Mesh& mesh = scene_->meshes[tri.mesh];
    const uint32_t i0 = mesh.indices[tri.first_index], i1 = mesh.indices[tri.first_index + 1],
                   i2 = mesh.indices[tri.first_index + 2];
    const double w = 1.0 - hit.u - hit.v;
    Surface s;
    s.triangle = hit.triangle;
    s.position = tri.v0 + tri.e1 * hit.u + tri.e2 * hit.v;
    Vec3d ng = cross(tri.e1, tri.e2);
    ng = normalize(ng);
    if (dot(ng, ray.dir) > 0.0) ng = -ng;
    s.geometric_normal = ng;
    s.shading_normal = ng;
    bool flipped = false;
    Vec3d n_file = ng; // the interpolated normal before it is turned to the ray
    if (!mesh.normals.empty()) {
        const Vec3d n = to_d(mesh.normals[i0]) * w + to_d(mesh.normals[i1]) * hit.u +
                        to_d(mesh.normals[i2]) * hit.v;
        const double len = length(n);
        if (len > 1e-12) {
            flipped = dot(n, ng) < 0.0;
            n_file = n * (1.0 / len);
            s.shading_normal = flipped ? -n_file : n_file;
        }
    }
    texcoords(mesh, tri.first_index, hit.u, hit.v, s.uv, s.uv1);
    // The footprint: each neighbouring ray met with the triangle's plane, in barycentrics.
    auto footprint = [&](const Ray* r, double duv[2][2]) {
        if (!r) return;
        const Vec3d n = cross(tri.e1, tri.e2);
        const double denom = dot(n, r->dir);
        if (denom == 0.0) return;
        const Vec3d p = r->origin + r->dir * (dot(n, tri.v0 - r->origin) / denom);
        // Solve p - v0 = a e1 + b e2 in the least-squares sense (p lies in the plane).
        const Vec3d d = p - tri.v0;
        const double e11 = dot(tri.e1, tri.e1), e12 = dot(tri.e1, tri.e2),
                     e22 = dot(tri.e2, tri.e2);
        const double det = e11 * e22 - e12 * e12;
        if (det == 0.0) return;
        const double a = (e22 * dot(d, tri.e1) - e12 * dot(d, tri.e2)) / det;
        const double b = (e11 * dot(d, tri.e2) - e12 * dot(d, tri.e1)) / det;
        double uv0[2], uv1[2];
        texcoords(mesh, tri.first_index, a, b, uv0, uv1);
        for (int c = 0; c < 2; ++c) {
            duv[0][c] = uv0[c] - s.uv[c];
            duv[1][c] = uv1[c] - s.uv1[c];
        }
    };
    footprint(ray_dx, s.duv_dx);
    footprint(ray_dy, s.duv_dy);

    s.material = mesh.material;
    const scene::Material& m = scene_->materials[size_t(mesh.material)];
    const auto base = sample_texture(m.base_color_texture, s, {1, 1, 1, 1});
    s.albedo = {m.base_color[0] * base[0], m.base_color[1] * base[1], m.base_color[2] * base[2]};
    s.alpha = m.base_color[3] * base[3];
    const auto e = sample_texture(m.emissive_texture, s, {1, 1, 1, 1});
    s.emissive = mul(to_d(m.emissive), Vec3d{e[0], e[1], e[2]});
    // glTF: roughness in the green channel of the metallic-roughness texture, metallic blue.
    const auto mr = sample_texture(m.metallic_roughness_texture, s, {1, 1, 1, 1});
    s.roughness = m.roughness * mr[1];
    s.metallic = m.metallic * mr[2];
    s.occlusion = 1.0 + m.occlusion_strength *
                            (sample_texture(m.occlusion_texture, s, {1, 1, 1, 1})[0] - 1.0);
    if (m.normal_texture.texture >= 0 && mesh.tangents.size() == mesh.positions.size()) {
        const auto& t0 = mesh.tangents[i0];
        const auto& t1 = mesh.tangents[i1];
        const auto& t2 = mesh.tangents[i2];
        Vec3d t = Vec3d{t0[0], t0[1], t0[2]} * w + Vec3d{t1[0], t1[1], t1[2]} * hit.u +
                  Vec3d{t2[0], t2[1], t2[2]} * hit.v;
        const double sign = t0[3] * w + t1[3] * hit.u + t2[3] * hit.v < 0 ? -1.0 : 1.0;
        t = normalize(t - n_file * dot(n_file, t));
        const Vec3d b = cross(n_file, t) * sign;
        const auto c = sample_texture(m.normal_texture, s, {0.5, 0.5, 1, 1});
        const double x = (2 * c[0] - 1) * m.normal_scale, y = (2 * c[1] - 1) * m.normal_scale,
                     z = 2 * c[2] - 1;
        const Vec3d mapped = normalize(t * x + b * y + n_file * z);
        if (finite(mapped)) s.shading_normal = flipped ? -mapped : mapped;
    }
    return s;
}

Vec3d Tracer::shade(const Surface& s) const {
    Vec3d irradiance_over_pi = to_d(scene_->ambient) * s.occlusion;
    for (const scene::Light& light : scene_->lights) {
        const Vec3d color = to_d(light.color) * double(light.intensity);
        Vec3d l;
        double e = 1.0;
        if (light.type == scene::Light::Type::Directional) {
            l = -normalize(to_d(light.direction));
        } else {
            const Vec3d d = to_d(light.position) - s.position;
            const double dist2 = dot(d, d);
            if (dist2 == 0.0) continue;
            const double dist = std::sqrt(dist2);
            l = d * (1.0 / dist);
            e = 1.0 / dist2;
            if (light.range && *light.range > 0.0f) {
                const double r = dist / *light.range;
                const double window = std::clamp(1.0 - r * r * r * r, 0.0, 1.0);
                e *= window * window;
            }
            if (light.type == scene::Light::Type::Spot) {
                const double cos_outer = std::cos(double(light.outer_cone));
                const double cos_inner = std::cos(double(light.inner_cone));
                const double scale = 1.0 / std::max(1e-3, cos_inner - cos_outer);
                const double cd = dot(normalize(to_d(light.direction)), -l);
                const double att = std::clamp((cd - cos_outer) * scale, 0.0, 1.0);
                e *= att * att;
            }
        }
        const double cos_theta = std::max(0.0, dot(s.shading_normal, l));
        irradiance_over_pi = irradiance_over_pi + color * (e * cos_theta / kPi);
    }
    return s.emissive + mul(s.albedo, irradiance_over_pi);
}

Vec3d Tracer::trace_radiance(const Ray& ray, const Vec3d& sky, bool* hit, double* distance) const {
    const auto h = intersect(ray);
    if (hit) *hit = h.has_value();
    if (distance) *distance = h ? h->t : double(kSkyDepth);
    if (!h) return sky;
    return shade(surface(ray, *h));
}

double Tracer::ambient_occlusion(const Surface& s, double radius_m, uint32_t samples,
                                 Rng& rng) const {
    if (samples == 0) fail("ambient occlusion needs at least one sample");
    Vec3d t, b;
    basis(s.shading_normal, t, b);
    const Vec3d origin = offset_origin(s);
    uint32_t open = 0;
    for (uint32_t k = 0; k < samples; ++k) {
        double u1, u2, x, y;
        stratified(k, samples, rng, u1, u2);
        // Malley's method: uniform on the disc, lifted to the hemisphere = cosine-weighted.
        concentric_disc(u1, u2, x, y);
        const double z = std::sqrt(std::max(0.0, 1.0 - x * x - y * y));
        const Vec3d dir = t * x + b * y + s.shading_normal * z;
        // Below the geometric surface (an interpolated normal tilts the hemisphere): the
        // surface itself blocks it.
        if (dot(dir, s.geometric_normal) <= 0.0) continue;
        Ray r;
        r.origin = origin;
        r.dir = normalize(dir);
        r.tmax = radius_m;
        r.ignore = s.triangle;
        if (!occluded(r)) ++open;
    }
    return double(open) / samples;
}

Tracer::Reflection Tracer::mirror_reflection(const Surface& s, const Vec3d& view_dir,
                                             const Vec3d& sky) const {
    Reflection out;
    const Vec3d& n = s.shading_normal;
    const Vec3d r = view_dir - n * (2.0 * dot(view_dir, n));
    if (dot(r, s.geometric_normal) <= 0.0) return out;
    Ray ray;
    ray.origin = offset_origin(s);
    ray.dir = normalize(r);
    ray.ignore = s.triangle;
    bool hit = false;
    out.radiance = trace_radiance(ray, sky, &hit, &out.distance);
    out.hit_fraction = hit ? 1.0 : 0.0;
    out.valid = 1;
    return out;
}

Tracer::Reflection Tracer::glossy_reflection(const Surface& s, const Vec3d& view_dir,
                                             double roughness, uint32_t samples, const Vec3d& sky,
                                             Rng& rng) const {
    if (samples == 0) fail("glossy reflection needs at least one sample");
    Reflection out;
    Vec3d t, b;
    basis(s.shading_normal, t, b);
    const Vec3d v = -view_dir;
    const double alpha = roughness * roughness;
    const Vec3d origin = offset_origin(s);
    Vec3d sum;
    double distance_sum = 0.0;
    uint32_t hits = 0;
    for (uint32_t k = 0; k < samples; ++k) {
        double u1, u2;
        stratified(k, samples, rng, u1, u2);
        // Inverse of the GGX CDF of theta_h under the pdf D(h) cos(theta_h).
        const double cos2 = (1.0 - u1) / (1.0 + (alpha * alpha - 1.0) * u1);
        const double cos_h = std::sqrt(std::clamp(cos2, 0.0, 1.0));
        const double sin_h = std::sqrt(std::max(0.0, 1.0 - cos_h * cos_h));
        const double phi = 2.0 * kPi * u2;
        const Vec3d h =
            t * (sin_h * std::cos(phi)) + b * (sin_h * std::sin(phi)) + s.shading_normal * cos_h;
        const double vh = dot(v, h);
        if (vh <= 0.0) continue;
        const Vec3d r = h * (2.0 * vh) - v;
        if (dot(r, s.geometric_normal) <= 0.0) continue;
        Ray ray;
        ray.origin = origin;
        ray.dir = normalize(r);
        ray.ignore = s.triangle;
        bool hit = false;
        double dist = 0.0;
        sum = sum + trace_radiance(ray, sky, &hit, &dist);
        ++out.valid;
        if (hit) {
            ++hits;
            distance_sum += dist;
        }
    }
    if (out.valid == 0) return out;
    out.radiance = sum * (1.0 / out.valid);
    out.hit_fraction = double(hits) / out.valid;
    out.distance = hits ? distance_sum / hits : double(kSkyDepth);
    return out;
}

// ---- Camera ----------------------------------------------------------------------------

CameraModel::CameraModel(const scene::Camera& c, uint32_t w, uint32_t h) : width(w), height(h) {
    if (w == 0 || h == 0) fail("image size must be at least 1x1");
    if (!(c.yfov > 0.0f && c.yfov < 3.14159f))
        fail("camera yfov must be in (0, pi) radians, got " + std::to_string(c.yfov));
    if (!(std::isfinite(c.aspect) && c.aspect >= 0.0f))
        fail("camera aspect must be 0 (from the image) or positive, got " +
             std::to_string(c.aspect));
    if (!(std::isfinite(c.znear) && c.znear >= 0.0f))
        fail("camera znear must be finite and >= 0, got " + std::to_string(c.znear));
    if (c.zfar && !(*c.zfar > c.znear))
        fail("camera zfar (" + std::to_string(*c.zfar) + ") must exceed znear (" +
             std::to_string(c.znear) + ")");
    const auto& m = c.world_from_camera;
    for (float f : m)
        if (!std::isfinite(f)) fail("camera world_from_camera has a non-finite entry");
    Vec3d axes[3];
    for (int col = 0; col < 3; ++col) {
        axes[col] = {m[size_t(col * 4)], m[size_t(col * 4 + 1)], m[size_t(col * 4 + 2)]};
        if (length(axes[col]) == 0.0) fail("camera world_from_camera has a zero axis");
        axes[col] = normalize(axes[col]);
    }
    for (int i = 0; i < 3; ++i)
        if (std::fabs(dot(axes[i], axes[(i + 1) % 3])) > 1e-3)
            fail("camera world_from_camera is sheared: its axes are not orthogonal");
    if (dot(cross(axes[0], axes[1]), axes[2]) < 0.0)
        fail("camera world_from_camera is a reflection (left-handed axes)");
    // The axes as given (only their lengths normalised, not re-orthogonalised), and the
    // exact inverse: a rasteriser's view matrix inverts the same float matrix.
    right = axes[0];
    up = axes[1];
    back = axes[2];
    const double det = dot(cross(right, up), back);
    inverse_rows[0] = cross(up, back) * (1.0 / det);
    inverse_rows[1] = cross(back, right) * (1.0 / det);
    inverse_rows[2] = cross(right, up) * (1.0 / det);
    eye = {m[12], m[13], m[14]};
    tan_half_y = std::tan(0.5 * double(c.yfov));
    const double aspect = c.aspect > 0.0f ? double(c.aspect) : double(w) / double(h);
    tan_half_x = tan_half_y * aspect;
    znear = c.znear;
    if (c.zfar) zfar = *c.zfar;
}

Vec3d CameraModel::camera_direction(double px, double py) const {
    return {(2.0 * px / width - 1.0) * tan_half_x, (1.0 - 2.0 * py / height) * tan_half_y, -1.0};
}
Vec3d CameraModel::to_world_direction(const Vec3d& d) const {
    return right * d.x + up * d.y + back * d.z;
}
Vec3d CameraModel::to_view_point(const Vec3d& p) const {
    return to_view_direction(p - eye);
}
Vec3d CameraModel::to_view_direction(const Vec3d& d) const {
    return {dot(inverse_rows[0], d), dot(inverse_rows[1], d), dot(inverse_rows[2], d)};
}
Ray CameraModel::primary_ray(double px, double py) const {
    const Vec3d d = to_world_direction(camera_direction(px, py)); // view z = -1
    const double len = length(d);                                 // planar depth = t / len
    Ray r;
    r.origin = eye;
    r.dir = d * (1.0 / len);
    r.tmin = znear * len;
    r.tmax = zfar * len;
    return r;
}

// ---- Rendering -------------------------------------------------------------------------

namespace {

enum Stream : uint64_t { kStreamAo = 1, kStreamGlossy = 2, kStreamLens = 3 };

void check_options(const RenderOptions& o) {
    if (o.width == 0 || o.height == 0 || o.width > 16384 || o.height > 16384)
        fail("image size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
             " is outside 1..16384");
    if (o.tile_px == 0) fail("tile_px must be at least 1");
    if (!finite(to_d(o.sky_radiance))) fail("sky_radiance must be finite");
}

// Runs fn(x, y) for every pixel on `threads` threads pulling tiles from a shared counter.
// Each pixel's result depends only on (x, y) and the seed, so the split does not matter.
template <class Fn> void for_each_pixel(const RenderOptions& o, Fn&& fn) {
    const uint32_t tiles_x = (o.width + o.tile_px - 1) / o.tile_px;
    const uint32_t tiles_y = (o.height + o.tile_px - 1) / o.tile_px;
    const uint32_t tiles = tiles_x * tiles_y;
    unsigned threads = o.threads ? o.threads : std::max(1u, std::thread::hardware_concurrency());
    threads = std::min<unsigned>(threads, tiles);
    std::atomic<uint32_t> next{0};
    std::exception_ptr error;
    std::mutex error_mutex;
    auto worker = [&] {
        try {
            for (uint32_t tile; (tile = next.fetch_add(1)) < tiles;) {
                const uint32_t x0 = (tile % tiles_x) * o.tile_px, y0 = (tile / tiles_x) * o.tile_px;
                for (uint32_t y = y0; y < std::min(o.height, y0 + o.tile_px); ++y)
                    for (uint32_t x = x0; x < std::min(o.width, x0 + o.tile_px); ++x)
                        fn(x, y);
            }
        } catch (...) {
            std::lock_guard lock(error_mutex);
            if (!error) error = std::current_exception();
            next = tiles; // stop the others
        }
    };
    std::vector<std::thread> pool;
    for (unsigned i = 1; i < threads; ++i)
        pool.emplace_back(worker);
    worker();
    for (auto& t : pool)
        t.join();
    if (error) std::rethrow_exception(error);
}

void put(Image& img, uint32_t x, uint32_t y, std::initializer_list<double> values) {
    float* p = img.at(x, y);
    for (double v : values)
        *p++ = float(v);
}

} // namespace

PrimaryImages render_primary(const Tracer& tracer, const scene::Camera& camera,
                             const RenderOptions& o) {
    check_options(o);
    const CameraModel cam(camera, o.width, o.height);
    PrimaryImages out{Image(o.width, o.height, 1, kSkyDepth),
                      Image(o.width, o.height, 3),
                      Image(o.width, o.height, 1, -1.0f),
                      Image(o.width, o.height, 4),
                      Image(o.width, o.height, 4),
                      Image(o.width, o.height, 2)};
    for_each_pixel(o, [&](uint32_t x, uint32_t y) {
        const Ray ray = cam.primary_ray(x + 0.5, y + 0.5);
        const auto hit = tracer.intersect(ray);
        if (!hit) {
            put(out.color, x, y, {o.sky_radiance[0], o.sky_radiance[1], o.sky_radiance[2], 0});
            return;
        }
        const Ray ray_dx = cam.primary_ray(x + 1.5, y + 0.5),
                  ray_dy = cam.primary_ray(x + 0.5, y + 1.5);
        const Surface s = tracer.surface(ray, *hit, &ray_dx, &ray_dy);
        const Vec3d p = cam.to_view_point(s.position);
        const Vec3d n = cam.to_view_direction(s.shading_normal);
        const Vec3d c = tracer.shade(s);
        put(out.depth, x, y, {-p.z});
        put(out.normal, x, y, {n.x, n.y, n.z});
        put(out.material, x, y, {double(s.material)});
        put(out.pbr, x, y, {s.roughness, s.metallic});
        put(out.position, x, y, {p.x, p.y, p.z, 1});
        put(out.color, x, y, {c.x, c.y, c.z, 1});
    });
    return out;
}

Image render_ao(const Tracer& tracer, const scene::Camera& camera, const RenderOptions& o,
                const AoSettings& ao) {
    check_options(o);
    if (!(std::isfinite(ao.radius_m) && ao.radius_m > 0.0))
        fail("AO radius_m must be positive and finite, got " + std::to_string(ao.radius_m));
    if (ao.samples == 0) fail("AO samples must be at least 1");
    const CameraModel cam(camera, o.width, o.height);
    Image out(o.width, o.height, 1, 1.0f);
    for_each_pixel(o, [&](uint32_t x, uint32_t y) {
        const Ray ray = cam.primary_ray(x + 0.5, y + 0.5);
        const auto hit = tracer.intersect(ray);
        if (!hit) return;
        Rng rng(x, y, o.seed, kStreamAo);
        put(out, x, y,
            {tracer.ambient_occlusion(tracer.surface(ray, *hit), ao.radius_m, ao.samples, rng)});
    });
    return out;
}

ReflectionImages render_reflection(const Tracer& tracer, const scene::Camera& camera,
                                   const RenderOptions& o, const ReflectionSettings& settings) {
    check_options(o);
    if (settings.glossy && settings.samples == 0) fail("glossy reflection samples must be >= 1");
    if (settings.roughness && !(*settings.roughness >= 0.0 && *settings.roughness <= 1.0))
        fail("reflection roughness must be in [0, 1], got " + std::to_string(*settings.roughness));
    const CameraModel cam(camera, o.width, o.height);
    const Vec3d sky = to_d(o.sky_radiance);
    ReflectionImages out{Image(o.width, o.height, 4), Image(o.width, o.height, 1, kSkyDepth)};
    for_each_pixel(o, [&](uint32_t x, uint32_t y) {
        const Ray ray = cam.primary_ray(x + 0.5, y + 0.5);
        const auto hit = tracer.intersect(ray);
        if (!hit) return;
        const Surface s = tracer.surface(ray, *hit);
        Tracer::Reflection r;
        if (settings.glossy) {
            Rng rng(x, y, o.seed, kStreamGlossy);
            const double roughness = settings.roughness ? *settings.roughness : s.roughness;
            r = tracer.glossy_reflection(s, ray.dir, std::clamp(roughness, 0.0, 1.0),
                                         settings.samples, sky, rng);
        } else {
            r = tracer.mirror_reflection(s, ray.dir, sky);
        }
        if (r.valid == 0) return;
        put(out.radiance, x, y, {r.radiance.x, r.radiance.y, r.radiance.z, r.hit_fraction});
        put(out.distance, x, y, {r.distance});
    });
    return out;
}

ThinLens resolve_lens(const scene::Camera& camera, const ThinLensSettings& s) {
    auto pick = [](const std::optional<double>& a, const std::optional<float>& b,
                   const char* name) {
        if (!a && !b)
            fail(std::string("thin lens: ") + name +
                 " is set neither in the settings nor on the scene camera");
        const double v = a ? *a : double(*b);
        if (!(std::isfinite(v) && v > 0.0))
            fail(std::string("thin lens: ") + name + " must be positive and finite, got " +
                 std::to_string(v));
        return v;
    };
    ThinLens lens;
    lens.focal_length_mm = pick(s.focal_length_mm, camera.focal_length_mm, "focal_length_mm");
    lens.f_stop = pick(s.f_stop, camera.f_stop, "f_stop");
    lens.focus_distance_m = pick(s.focus_distance_m, camera.focus_distance_m, "focus_distance_m");
    return lens;
}

double coc_diameter_px(const ThinLens& lens, const CameraModel& camera, double depth_m) {
    return lens.aperture_m() * std::fabs(1.0 / lens.focus_distance_m - 1.0 / depth_m) *
           camera.pixels_per_tangent();
}

Image render_thin_lens(const Tracer& tracer, const scene::Camera& camera, const RenderOptions& o,
                       const ThinLensSettings& settings) {
    check_options(o);
    if (settings.samples == 0) fail("thin lens samples must be at least 1");
    const ThinLens lens = resolve_lens(camera, settings);
    const CameraModel cam(camera, o.width, o.height);
    const Vec3d sky = to_d(o.sky_radiance);
    const double lens_radius = 0.5 * lens.aperture_m();
    Image out(o.width, o.height, 4);
    for_each_pixel(o, [&](uint32_t x, uint32_t y) {
        // The point of the focus plane the pinhole ray through the pixel centre meets.
        const Vec3d focus = cam.camera_direction(x + 0.5, y + 0.5) * lens.focus_distance_m;
        Rng rng(x, y, o.seed, kStreamLens);
        Vec3d sum;
        uint32_t hits = 0;
        for (uint32_t k = 0; k < settings.samples; ++k) {
            double u1, u2, lx, ly;
            stratified(k, settings.samples, rng, u1, u2);
            concentric_disc(u1, u2, lx, ly);
            const Vec3d lens_point = {lx * lens_radius, ly * lens_radius, 0.0};
            const Vec3d d = focus - lens_point;
            const Vec3d world_dir = cam.to_world_direction(d);
            const double len = length(world_dir); // planar depth = t * -d.z / len
            Ray ray;
            ray.origin = cam.eye + cam.to_world_direction(lens_point);
            ray.dir = world_dir * (1.0 / len);
            ray.tmin = cam.znear * len / -d.z; // clip planar depth to [znear, zfar]
            ray.tmax = cam.zfar * len / -d.z;
            bool hit = false;
            sum = sum + tracer.trace_radiance(ray, sky, &hit);
            hits += hit;
        }
        const double inv = 1.0 / settings.samples;
        put(out, x, y, {sum.x * inv, sum.y * inv, sum.z * inv, hits * inv});
    });
    return out;
}

Image render_supersampled(const Tracer& tracer, const scene::Camera& camera, const RenderOptions& o,
                          uint32_t n) {
    check_options(o);
    if (n == 0 || n > 64) fail("samples_per_axis must be in 1..64, got " + std::to_string(n));
    const CameraModel cam(camera, o.width, o.height);
    const Vec3d sky = to_d(o.sky_radiance);
    Image out(o.width, o.height, 4);
    const double inv_n2 = 1.0 / (double(n) * n);
    for_each_pixel(o, [&](uint32_t x, uint32_t y) {
        Vec3d sum;
        uint32_t hits = 0;
        for (uint32_t j = 0; j < n; ++j)
            for (uint32_t i = 0; i < n; ++i) {
                const double sx = (n * i + j + 0.5) * inv_n2, sy = (n * j + i + 0.5) * inv_n2;
                bool hit = false;
                sum = sum + tracer.trace_radiance(cam.primary_ray(x + sx, y + sy), sky, &hit);
                hits += hit;
            }
        put(out, x, y, {sum.x * inv_n2, sum.y * inv_n2, sum.z * inv_n2, hits * inv_n2});
    });
    return out;
}

} // namespace ag::rt
