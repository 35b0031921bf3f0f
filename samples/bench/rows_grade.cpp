// Rows of color_grade.
#include "engine/io/cube.h"
#include "engine/io/half.h"
#include "rows.h"
#include "support/grade_reference.h"

#include <algorithm>
#include <filesystem>
#include <random>

namespace ag::bench {

// color_grade: LUTs sampled from the warm_contrast look (tests/support/grade_reference.h),
// applied to uniform random colours of [0, 1]^3 and measured against the look itself, in
// 8-bit codes; the CDL row against its fp64 closed form on the HDR test frame.
void grade_rows(std::vector<Row>& r, const Settings&) {
    namespace rg = ref::grade;
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / "afterglow-bench";
    std::filesystem::create_directories(dir);
    auto unit_cube = [](uint32_t w, uint32_t h) {
        std::mt19937 rng(1);
        std::uniform_real_distribution<float> u(0.0f, 1.0f);
        Image img(w, h, 4, 1.0f);
        for (size_t i = 0; i < img.pixel_count(); ++i)
            for (int c = 0; c < 3; ++c)
                // fp16 values, so the graph's RGBA16F copy is exact and the error is the LUT's.
                img.data[4 * i + c] = half_to_float(float_to_half(u(rng)));
        return img;
    };
    auto look = [](const double in[3], double out[3]) {
        const rg::Rgb y = rg::warm_contrast_look(
            {std::min(in[0], 1.0), std::min(in[1], 1.0), std::min(in[2], 1.0)});
        for (int c = 0; c < 3; ++c)
            out[c] = std::max(y[c], 0.0); // the node clamps its output at 0
    };
    for (uint32_t n : {17u, 33u, 65u}) {
        const std::string lut = (dir / ("warm_contrast_" + std::to_string(n) + ".cube")).string();
        write_cube(lut, rg::make_lut3d(n, rg::warm_contrast_look), 9);
        for (const char* interp : {"trilinear", "tetrahedral"})
            for (const char* storage : {"fp32", "fp16"}) {
                if (std::string(storage) == "fp16" && n != 33) continue;
                Row row{"color_grade",
                        std::string(interp) + " " + std::to_string(n) + "^3 " + storage,
                        R"({"id":"fx","type":"color_grade","inputs":{"color":"scene.color"},)"
                        R"("params":{"lut":")" +
                            lut + R"(","shaper":"none","interpolation":")" + interp +
                            R"(","lut_storage":")" + storage + R"("}})",
                        look,
                        true,
                        n == 33 && std::string(interp) == "tetrahedral" &&
                            std::string(storage) == "fp32"};
                row.input = unit_cube;
                r.push_back(std::move(row));
            }
    }
    rg::Cdl g;
    g.slope = {1.2, 1.0, 0.8};
    g.offset = {0.01, 0.0, -0.02};
    g.power = {1.1, 0.95, 1.3};
    g.saturation = 1.3;
    g.contrast = 1.2;
    r.push_back({"color_grade", "analytic CDL + saturation + contrast, no LUT",
                 R"({"id":"fx","type":"color_grade","inputs":{"color":"scene.color"},"params":{)"
                 R"("slope_r":1.2,"slope_b":0.8,"offset_r":0.01,"offset_b":-0.02,"power_r":1.1,)"
                 R"("power_g":0.95,"power_b":1.3,"saturation":1.3,"contrast":1.2}})",
                 [g](const double in[3], double out[3]) {
                     const rg::Rgb y = rg::analytic({in[0], in[1], in[2]}, g);
                     for (int c = 0; c < 3; ++c)
                         out[c] = std::min(y[c], 65504.0);
                 },
                 false, false});
    rg::Cdl sop = g;
    sop.power = {1, 1, 1};
    sop.contrast = 1;
    r.push_back({"color_grade", "analytic slope/offset + saturation (no pow), no LUT",
                 R"({"id":"fx","type":"color_grade","inputs":{"color":"scene.color"},"params":{)"
                 R"("slope_r":1.2,"slope_b":0.8,"offset_r":0.01,"offset_b":-0.02,)"
                 R"("saturation":1.3}})",
                 [sop](const double in[3], double out[3]) {
                     const rg::Rgb y = rg::analytic({in[0], in[1], in[2]}, sop);
                     for (int c = 0; c < 3; ++c)
                         out[c] = std::min(y[c], 65504.0);
                 },
                 false, false});
    // The LUT rows share the warm_contrast look as their truth; each analytic row is its own.
    for (Row& row : r)
        if (row.node == "color_grade" && row.group.empty())
            row.group = row.setting.find("analytic") == 0 ? "color_grade " + row.setting
                                                          : "color_grade: warm_contrast LUTs";
}

} // namespace ag::bench
