#include "support/fog_truth.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>
#include <vector>

namespace ag::fogtruth {

namespace {

using fogref::V3;

rt::Vec3d to_d(const V3& v) {
    return {v[0], v[1], v[2]};
}

} // namespace

Images render(const rt::Tracer& tracer, const scene::Camera& camera, const rt::RenderOptions& o,
              const fogref::Medium& m, const Settings& settings) {
    if (settings.steps == 0) throw std::invalid_argument("fog truth: steps must be >= 1");
    const rt::CameraModel cam(camera, o.width, o.height);
    const rt::Vec3d sky = {o.sky_radiance[0], o.sky_radiance[1], o.sky_radiance[2]};
    Images out{Image(o.width, o.height, 4, 1.0f), Image(o.width, o.height, 4, 1.0f),
               Image(o.width, o.height, 1, rt::kSkyDepth)};
    auto pixel = [&](uint32_t x, uint32_t y) {
        const rt::Ray ray = cam.primary_ray(x + 0.5, y + 0.5);
        bool hit = false;
        double dist = 0;
        const rt::Vec3d bg = tracer.trace_radiance(ray, sky, &hit, &dist);
        const V3 d = {ray.dir.x, ray.dir.y, ray.dir.z};
        const V3 eye = {ray.origin.x, ray.origin.y, ray.origin.z};
        const double t1 = hit ? dist : m.sky_m;
        if (hit) {
            const rt::Vec3d cd = cam.camera_direction(x + 0.5, y + 0.5);
            out.depth.at(x, y)[0] = float(dist / std::sqrt(cd.x * cd.x + cd.y * cd.y + 1.0));
        }
        const double t0 = std::min(m.start_m, t1);
        const double dt = (t1 - t0) / settings.steps;
        const double phase = fogref::henyey_greenstein(m.g, fogref::dot(d, m.sun_dir));
        double transmittance = 1.0;
        V3 in = {0, 0, 0};
        for (uint32_t i = 0; i < settings.steps; ++i) {
            const double s = t0 + (i + 0.5) * dt;
            const V3 p = {eye[0] + s * d[0], eye[1] + s * d[1], eye[2] + s * d[2]};
            const double seg = -std::expm1(-fogref::density_at(m, p[1]) * dt);
            bool lit = true;
            if (settings.shadows) {
                rt::Ray shadow;
                shadow.origin = to_d(p);
                shadow.dir = to_d(m.sun_dir);
                shadow.tmin = 1e-4;
                lit = !tracer.occluded(shadow);
            }
            const double w = transmittance * seg;
            for (int c = 0; c < 3; ++c)
                in[c] += w * (m.ambient[c] + (lit ? m.sun[c] * phase : 0.0));
            transmittance *= 1.0 - seg;
        }
        // The node's maximum opacity caps 1 - T; the truth scales its in-scattering alike.
        const double opacity = 1.0 - transmittance;
        const double keep = opacity > m.max_opacity ? m.max_opacity / opacity : 1.0;
        const double bgv[3] = {bg.x, bg.y, bg.z};
        for (int c = 0; c < 3; ++c) {
            out.primary.at(x, y)[c] = float(bgv[c]);
            out.color.at(x, y)[c] = float(bgv[c] * (1.0 - opacity * keep) + in[c] * keep);
        }
    };
    const unsigned threads = std::max(1u, o.threads);
    std::vector<std::thread> pool;
    for (unsigned k = 0; k < threads; ++k)
        pool.emplace_back([&, k] {
            for (uint32_t y = k; y < o.height; y += threads)
                for (uint32_t x = 0; x < o.width; ++x)
                    pixel(x, y);
        });
    for (std::thread& t : pool)
        t.join();
    return out;
}

} // namespace ag::fogtruth
