// fog: height fog by single scattering along each view ray, in closed form from the planar
// depth and the camera (shaders/include/pw_fog.glsl). Pointwise given the depth, so it
// fuses with the pointwise nodes after it. Conventions (glTF): world +Y up, metres; the
// sun is given by azimuth and elevation in world space (fog_sun_direction).
#include "passes/fog.h"

#include "engine/base/error.h"
#include "engine/nodes/view.h"

#include <algorithm>
#include <cmath>

namespace ag::nodes {

namespace {
struct FogPush {
    float inscatter[4];
    float sun[4];     // rgb illuminance, w = g
    float sun_dir[4]; // xyz towards the sun, w = max opacity
    float tan_half[2];
    float density, falloff, fog_height, start_m, sky_m, pad;
};
} // namespace

std::array<double, 3> fog_sun_direction(double azimuth_deg, double elevation_deg) {
    const double k = 3.14159265358979323846 / 180.0;
    const double az = azimuth_deg * k, el = elevation_deg * k;
    return {std::cos(el) * std::sin(az), std::sin(el), -std::cos(el) * std::cos(az)};
}

std::vector<ParamSpec> sun_params(const std::string& what) {
    return {
        number("sun_intensity", 3.0, {0, 10000}, "lux",
               "the sun's illuminance, times its colour: " + what),
        number("sun_color_r", 1.0, {0, 1}, "", "sun colour, red"),
        number("sun_color_g", 0.96, {0, 1}, "", "sun colour, green"),
        number("sun_color_b", 0.9, {0, 1}, "", "sun colour, blue"),
        number("sun_azimuth_deg", 132.0, {-360, 360}, "deg",
               "direction towards the sun about +Y, from -Z towards +X (the demo scene's sun)"),
        number("sun_elevation_deg", 53.0, {-90, 90}, "deg",
               "angle of the direction towards the sun above the horizon"),
        number("g", 0.6, {-0.95, 0.95}, "",
               "Henyey-Greenstein asymmetry: > 0 scatters forwards (a halo around the sun)"),
    };
}

Sun sun_of(const Params& p, double scale) {
    Sun s{};
    const double e = scale * p.number("sun_intensity");
    s.rgb[0] = float(e * p.number("sun_color_r"));
    s.rgb[1] = float(e * p.number("sun_color_g"));
    s.rgb[2] = float(e * p.number("sun_color_b"));
    s.rgb[3] = float(p.number("g"));
    const auto d = fog_sun_direction(p.number("sun_azimuth_deg"), p.number("sun_elevation_deg"));
    for (int i = 0; i < 3; ++i)
        s.dir[i] = float(d[i]);
    return s;
}

void require_depth_like_color(const BuildContext& ctx, graph::ResourceId color,
                              graph::ResourceId depth) {
    const graph::Extent ce = ctx.extent(color), de = ctx.extent(depth);
    if (ce.width != de.width || ce.height != de.height)
        fail_config("pass '" + ctx.id + "' (" + (ctx.type ? ctx.type->name : "?") +
                    "): the depth is " + std::to_string(de.width) + "x" +
                    std::to_string(de.height) + " but the colour " + std::to_string(ce.width) +
                    "x" + std::to_string(ce.height));
}

NodeType fog_node() {
    NodeType t;
    t.name = "fog";
    t.doc = "Height fog: single scattering along each view ray from the depth and the camera, "
            "an exponential-height (or homogeneous) medium integrated in closed form, with an "
            "ambient in-scattering colour and a Henyey-Greenstein sun term (not shadowed: see "
            "light_shafts). World +Y is up; the sun's azimuth is measured from -Z towards +X.";
    t.inputs = {{"color", "linear scene colour (HDR, before exposure)"},
                {"depth", "planar view depth in metres (the sky: 1e10, Inf, NaN or <= 0)"}};
    t.outputs = {{"color", "the colour seen through the fog"}};
    t.params = {
        choice("density_profile", "height", {{"height", ""}, {"homogeneous", ""}},
               "height: density e^(-height_falloff_per_m (y - fog_height_m)); homogeneous: the "
               "same density everywhere (height_falloff_per_m ignored)"),
        number("density_per_m", 0.02, {0, 100}, "1/m",
               "extinction coefficient at fog_height_m (0: no fog)"),
        number("height_falloff_per_m", 0.2, {0, 10}, "1/m",
               "how fast the density falls with height (0: homogeneous)"),
        number("fog_height_m", 0.0, {-10000, 10000}, "m",
               "world height (y) at which the density is density_per_m"),
        number("start_distance_m", 0.0, {0, 1e6}, "m", "no fog nearer than this along a ray"),
        number("sky_distance_m", 1000.0, {1, 1e6}, "m",
               "how far a ray that hits nothing (the sky) goes through the fog"),
        number("max_opacity", 1.0, {0, 1}, "", "the most the fog may cover (1 - transmittance)"),
        number("color_r", 0.30, {0, 1000}, "", "ambient in-scattered radiance, red"),
        number("color_g", 0.34, {0, 1000}, "", "ambient in-scattered radiance, green"),
        number("color_b", 0.40, {0, 1000}, "", "ambient in-scattered radiance, blue"),
    };
    for (ParamSpec& q : sun_params("the in-scattered sun term (0: none)"))
        t.params.push_back(std::move(q));
    t.build = [](BuildContext& ctx) {
        const Params& p = ctx.params;
        const ViewProjection v = view_projection(ctx, "fog");
        const graph::ResourceId src = ctx.input("color");
        const graph::ResourceId depth = ctx.input("depth");
        require_depth_like_color(ctx, src, depth);
        FogPush push{};
        push.inscatter[0] = float(p.number("color_r"));
        push.inscatter[1] = float(p.number("color_g"));
        push.inscatter[2] = float(p.number("color_b"));
        const Sun sun = sun_of(p);
        std::copy(sun.rgb, sun.rgb + 4, push.sun);
        std::copy(sun.dir, sun.dir + 3, push.sun_dir);
        push.sun_dir[3] = float(p.number("max_opacity"));
        push.tan_half[0] = v.tan_half[0];
        push.tan_half[1] = v.tan_half[1];
        push.density = float(p.number("density_per_m"));
        push.falloff = p.text("density_profile") == "homogeneous"
                           ? 0.0f
                           : float(p.number("height_falloff_per_m"));
        push.fog_height = float(p.number("fog_height_m"));
        push.start_m = float(p.number("start_distance_m"));
        push.sky_m = float(p.number("sky_distance_m"));
        // ctx.pointwise's pass plus the body's own reads (AG_PW_B2, AG_PW_B3), so it fuses.
        const graph::ResourceId out = ctx.image_like("color", src, graph::Format::RGBA16F);
        ctx.compute("",
                    {.shader = "fog.comp",
                     .uses = {{graph::kPointwiseIn, src, graph::Usage::StorageRead},
                              {graph::kPointwiseOut, out, graph::Usage::StorageWrite},
                              {"depth", depth, graph::Usage::Sampled, 0, 1, graph::Filter::Nearest},
                              {"frame", ctx.frame_constants(), graph::Usage::Uniform}},
                     .push = graph::push_bytes(push),
                     .cover = out,
                     .pointwise = "fog"});
        ctx.outputs["color"] = out;
    };
    return t;
}

} // namespace ag::nodes
