#include "engine/scene/tangents.h"

#include <cmath>

namespace ag::scene {

namespace {

struct D3 {
    double x = 0, y = 0, z = 0;
};
D3 operator-(D3 a, D3 b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
D3 operator+(D3 a, D3 b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
D3 operator*(D3 a, double s) {
    return {a.x * s, a.y * s, a.z * s};
}
double dot(D3 a, D3 b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
D3 cross(D3 a, D3 b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
D3 d3(const Vec3& v) {
    return {v[0], v[1], v[2]};
}
D3 unit(D3 v) {
    const double l = std::sqrt(dot(v, v));
    return l > 1e-30 ? v * (1.0 / l) : D3{};
}

} // namespace

void generate_tangents(Mesh& m, int texcoord) {
    const size_t n_tris = m.indices.size() / 3;
    auto uv_of = [&](uint32_t v) -> const std::array<float, 2>& {
        return texcoord == 1 ? m.uvs1[v] : m.uvs[v];
    };
    // Per triangle: the tangent dp/du, unit, and the sign of its UV mapping (0: no area).
    std::vector<D3> face_t(n_tris);
    std::vector<int> face_sign(n_tris, 0);
    for (size_t t = 0; t < n_tris; ++t) {
        const uint32_t a = m.indices[3 * t], b = m.indices[3 * t + 1], c = m.indices[3 * t + 2];
        const D3 e1 = d3(m.positions[b]) - d3(m.positions[a]);
        const D3 e2 = d3(m.positions[c]) - d3(m.positions[a]);
        const double du1 = double(uv_of(b)[0]) - uv_of(a)[0],
                     dv1 = double(uv_of(b)[1]) - uv_of(a)[1];
        const double du2 = double(uv_of(c)[0]) - uv_of(a)[0],
                     dv2 = double(uv_of(c)[1]) - uv_of(a)[1];
        const double det = du1 * dv2 - du2 * dv1;
        if (!(std::fabs(det) > 1e-20) || !std::isfinite(det)) continue;
        // p(u, v) linear over the triangle: dp/du = (e1 dv2 - e2 dv1) / det,
        // dp/dv = (e2 du1 - e1 du2) / det; the bitangent is -dp/dv (image up).
        const D3 dpdu = (e1 * dv2 - e2 * dv1) * (1.0 / det);
        const D3 up = (e1 * du2 - e2 * du1) * (1.0 / det);
        const D3 fn = cross(e1, e2);
        face_t[t] = unit(dpdu);
        face_sign[t] = dot(cross(fn, dpdu), up) < 0 ? -1 : 1;
    }
    // Split the vertices that triangles of both signs share: the negative corners move to a
    // copy of the vertex.
    const size_t nv = m.positions.size();
    std::vector<uint8_t> signs(nv, 0); // bit 0: a positive corner, bit 1: a negative one
    for (size_t t = 0; t < n_tris; ++t)
        for (size_t k = 0; k < 3; ++k)
            signs[m.indices[3 * t + k]] |= face_sign[t] < 0 ? 2 : face_sign[t] > 0 ? 1 : 0;
    std::vector<uint32_t> copy_of(nv, ~0u);
    auto duplicate = [&](uint32_t v) {
        if (copy_of[v] == ~0u) {
            copy_of[v] = uint32_t(m.positions.size());
            m.positions.push_back(m.positions[v]);
            m.normals.push_back(m.normals[v]);
            if (!m.uvs.empty()) m.uvs.push_back(m.uvs[v]);
            if (!m.uvs1.empty()) m.uvs1.push_back(m.uvs1[v]);
        }
        return copy_of[v];
    };
    for (size_t t = 0; t < n_tris; ++t)
        if (face_sign[t] < 0)
            for (size_t k = 0; k < 3; ++k)
                if (uint32_t& v = m.indices[3 * t + k]; v < nv && signs[v] == 3) v = duplicate(v);

    // Angle-weighted sums of the triangle tangents, projected onto each vertex's plane.
    const size_t total = m.positions.size();
    std::vector<D3> acc(total);
    std::vector<int> sign(total, 1);
    for (size_t t = 0; t < n_tris; ++t) {
        if (face_sign[t] == 0) continue;
        for (size_t k = 0; k < 3; ++k) {
            const uint32_t v = m.indices[3 * t + k];
            const D3 p = d3(m.positions[v]);
            const D3 ea = unit(d3(m.positions[m.indices[3 * t + (k + 1) % 3]]) - p);
            const D3 eb = unit(d3(m.positions[m.indices[3 * t + (k + 2) % 3]]) - p);
            const double angle = std::acos(std::fmax(-1.0, std::fmin(1.0, dot(ea, eb))));
            const D3 n = d3(m.normals[v]);
            const D3 projected = unit(face_t[t] - n * dot(n, face_t[t]));
            acc[v] = acc[v] + projected * angle;
            sign[v] = face_sign[t];
        }
    }
    m.tangents.resize(total);
    for (size_t v = 0; v < total; ++v) {
        const D3 n = d3(m.normals[v]);
        D3 t = unit(acc[v] - n * dot(n, acc[v]));
        if (dot(t, t) < 0.5) // no tangent from any triangle: any unit vector normal to n
            t = unit(std::fabs(n.x) < 0.9 ? cross(n, D3{1, 0, 0}) : cross(n, D3{0, 1, 0}));
        m.tangents[v] = {float(t.x), float(t.y), float(t.z), float(sign[v])};
    }
}

} // namespace ag::scene
