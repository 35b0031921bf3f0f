// afterglow-bench: speed against error. For each node and each method/setting it runs a
// small graph on the current device, takes the median of several runs of the node's GPU
// timestamps, and measures the output against an fp64 CPU reference of the same maths or,
// for the screen-space nodes, against the ray-traced ground truth of the same scene.
// Writes a CSV (and prints a table); scripts/plot_performance.py turns the CSV into
// docs/performance.md and a plot. A benchmark measures: nothing here asserts a time.
#include "embedding.h"
#include "engine/base/error.h"
#include "engine/config/config.h"
#include "engine/io/exr.h"
#include "engine/metrics/colour.h"
#include "engine/metrics/compare.h"
#include "engine/scene/test_frame.h"
#include "rows.h"
#include "support/reference.h"
#include "whole_graph.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace ag::bench {

// The taa section (rows_taa.cpp, --taa): speed in copies at w x h, the error against the
// supersampled truth at measure_w x measure_h; `image`: where to write the still camera's
// images side by side ("": nowhere).
void taa_section(vk::Context& ctx, vk::ShaderCompiler& shaders, uint32_t w, uint32_t h,
                 uint32_t measure_w, uint32_t measure_h, int runs, const std::string& image);
// The temporal ssr section (rows_ssr_temporal.cpp, --ssr-temporal), alike.
void ssr_temporal_section(vk::Context& ctx, vk::ShaderCompiler& shaders, uint32_t w, uint32_t h,
                          uint32_t measure_w, uint32_t measure_h, int runs);

Image cached_truth(const Settings& s, const std::string& key, const std::function<Image()>& make) {
    const std::filesystem::path path = std::filesystem::path(s.cache_dir) / (key + ".exr");
    if (std::filesystem::exists(path)) {
        const ExrFrame f = read_exr(path.string());
        // write_exr stores 1, 3 or 4 channels as Y / R,G,B / R,G,B,A.
        const std::vector<std::string> order =
            f.channels.size() == 1   ? std::vector<std::string>{"Y"}
            : f.channels.size() == 3 ? std::vector<std::string>{"R", "G", "B"}
                                     : std::vector<std::string>{"R", "G", "B", "A"};
        Image img(f.width, f.height, int(order.size()), 0.0f);
        for (size_t c = 0; c < order.size(); ++c) {
            const std::vector<float>& v = f.channels.at(order[c]);
            for (size_t i = 0; i < img.pixel_count(); ++i)
                img.data[i * order.size() + c] = v[i];
        }
        return img;
    }
    std::printf("computing ground truth %s ...\n", key.c_str());
    std::fflush(stdout);
    Image img = make();
    std::filesystem::create_directories(s.cache_dir);
    write_exr(path.string(), img, false);
    return img;
}

Measure compare(const std::string& label, const Image& got, const Image& want, int channels,
                const Image* mask, double scale) {
    double se = 0, worst = 0;
    size_t n = 0;
    for (uint32_t y = 0; y < want.height; ++y)
        for (uint32_t x = 0; x < want.width; ++x) {
            if (mask && !(mask->at(x, y)[0] > 0.5f)) continue;
            for (int c = 0; c < channels; ++c) {
                const double d = (double(got.at(x, y)[c]) - double(want.at(x, y)[c])) * scale;
                se += d * d;
                worst = std::max(worst, std::abs(d));
                ++n;
            }
        }
    return {label, n ? std::sqrt(se / double(n)) : 0.0, worst};
}

} // namespace ag::bench

using namespace ag;
using namespace ag::bench;

namespace {

std::vector<Row> rows(const Settings& s) {
    std::vector<Row> r;
    hdr_rows(r, s);
    hdr_output_rows(r, s);
    bloom_rows(r, s);
    camera_rows(r, s);
    grade_rows(r, s);
    ocio_rows(r, s);
    dof_rows(r, s);
    ssao_rows(r, s);
    ssr_rows(r, s);
    fog_rows(r, s);
    motion_blur_rows(r, s);
    return r;
}

// A CSV cell: empty for a value not measured.
std::string csv_cell(double v) {
    if (std::isnan(v)) return "";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// What a display shows of a row's output: display-encoded values as they are, a
// display-referred linear image sRGB-encoded (both clamped to [0,1]), RGB.
Image display_image(const Image& img, const Row& row) {
    Image d(img.width, img.height, 3);
    for (size_t i = 0; i < img.pixel_count(); ++i)
        for (int c = 0; c < 3; ++c) {
            const double v = std::clamp(double(img.data[i * img.channels + c]), 0.0, 1.0);
            d.data[i * 3 + c] = float(row.display_encoded ? v : metrics::linear_to_srgb(v));
        }
    return d;
}

// The error of an image row: against a per-pixel reference or a whole expected image.
std::vector<Measure> measure_image_row(const Row& row, const Image& input, const Image& out) {
    Image expected;
    if (row.image_reference) {
        Image clean = input;
        for (float& v : clean.data)
            v = float(ref::sanitize(v));
        expected = row.image_reference(clean);
    } else {
        expected = Image(input.width, input.height, 4, 1.0f);
        for (size_t px = 0; px < input.pixel_count(); ++px) {
            double in[3], want[3];
            for (int c = 0; c < 3; ++c)
                in[c] = ref::sanitize(input.data[px * 4 + c]);
            row.reference(in, want);
            for (int c = 0; c < 3; ++c)
                expected.data[px * 4 + c] = float(want[c]);
        }
    }
    // The expected image is fp32; an fp64 reference rounded to fp32 is far below any
    // node's fp16 error.
    Measure m = compare("", out, expected, 3, nullptr, row.display_encoded ? 255.0 : 1.0);
    if (row.display_encoded || row.display_referred) {
        const metrics::Perceptual p =
            metrics::perceptual(display_image(expected, row), display_image(out, row));
        m.flip_mean = p.flip_mean;
        m.de2000_p99 = p.de2000_p99;
    }
    return {m};
}

// The row's scene and frame: a scene to render, given images with their camera, or an
// image input (the test frame unless the row brings its own).
void setup(const Row& row, const Settings& set, const Image& frame, config::SceneInfo& scene,
           FrameInputs& in) {
    if (row.scene) {
        scene.width = set.scene_width;
        scene.height = set.scene_height;
        scene.scene = row.scene;
        scene.camera = row.scene->camera;
    } else if (row.scene_input) {
        const Row::SceneInput& si = row.scene_input();
        in = si.frame;
        scene.width = in.color.width;
        scene.height = in.color.height;
        scene.camera = si.camera;
        scene.slots = {"color"};
        if (in.depth) scene.slots.insert("depth");
        if (in.normal) scene.slots.insert("normal");
        for (const auto& [slot, img] : in.slots) scene.slots.insert(slot);
    } else {
        scene.width = set.width;
        scene.height = set.height;
        in.color = row.input ? row.input(set.width, set.height) : frame;
    }
}

struct Args {
    Settings settings;
    int runs = 7;
    std::string csv = "build/bench.csv";
    std::string filter;
    std::string graph_csv = "build/bench_graph.csv";
#ifdef AG_SOURCE_CONFIG_DIR
    std::string configs = AG_SOURCE_CONFIG_DIR; // the source tree's graph-configs/
#else
    std::string configs = "graph-configs";
#endif
    bool nodes = true, whole_graph = true, quick = false;
    std::string profile;     // --profile G.json: only that graph's per-pass costs
    bool on_demo = false;    // --profile-demo: profile on the demo G-buffer
    bool warm = false;       // --warm-start: only the default graph's warm start and setup split
    bool long_chain = false; // --long-chain: only the long gamma chains (whole_graph.cpp)
    bool lecture = false;    // --lecture: only lecture.json single-frame vs temporal, first frame
    bool lut_bake = false;   // --lut-bake: only the colour-LUT bake rows (rows_lut_bake.cpp)
    bool embedding = false;  // --embedding: only the embedding section (embedding.cpp)
    bool taa = false;        // --taa: only the taa section (rows_taa.cpp), at --size
    std::string taa_image;   // --taa-image: its still-camera picture
    std::string md;          // --md: the performance.md whose embedding section it rewrites
    uint32_t embed_width = 1920, embed_height = 1080;
    bool ssr_temporal = false; // --ssr-temporal: only the temporal ssr section
};

// --filter a,b,c: rows of any of the named nodes (one run, so their copy units agree).
bool matches_filter(const std::string& filter, const std::string& node) {
    size_t start = 0;
    while (start <= filter.size()) {
        const size_t comma = std::min(filter.find(',', start), filter.size());
        if (filter.compare(start, comma - start, node) == 0) return true;
        start = comma + 1;
    }
    return false;
}

bool parse_size(const std::string& v, uint32_t& w, uint32_t& h) {
    return std::sscanf(v.c_str(), "%ux%u", &w, &h) == 2 && w && h && w <= 16384 && h <= 16384;
}

} // namespace

int main(int argc, char** argv) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        const std::string s = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::cerr << s << " needs a value\n";
                std::exit(2);
            }
            return argv[++i];
        };
        if (s == "--size") {
            if (!parse_size(next(), a.settings.width, a.settings.height)) {
                std::cerr << "--size: expected WxH\n";
                return 2;
            }
        } else if (s == "--scene-size") {
            if (!parse_size(next(), a.settings.scene_width, a.settings.scene_height)) {
                std::cerr << "--scene-size: expected WxH\n";
                return 2;
            }
        } else if (s == "--runs") {
            a.runs = std::max(1, std::atoi(next().c_str()));
        } else if (s == "--csv") {
            a.csv = next();
        } else if (s == "--cache") {
            a.settings.cache_dir = next();
        } else if (s == "--filter") {
            a.filter = next();
            a.whole_graph = false;
        } else if (s == "--graph-csv") {
            a.graph_csv = next();
        } else if (s == "--configs") {
            a.configs = next();
        } else if (s == "--whole-graph-only") {
            a.nodes = false;
        } else if (s == "--quick") {
            a.quick = true;
        } else if (s == "--profile") {
            a.profile = next();
        } else if (s == "--warm-start") {
            a.warm = true;
        } else if (s == "--profile-demo") {
            a.on_demo = true;
        } else if (s == "--lecture") {
            a.lecture = true;
        } else if (s == "--lut-bake") {
            a.lut_bake = true;
        } else if (s == "--long-chain") {
            a.long_chain = true;
        } else if (s == "--embedding") {
            a.embedding = true;
        } else if (s == "--taa") {
            a.taa = true;
        } else if (s == "--ssr-temporal") {
            a.ssr_temporal = true;
        } else if (s == "--taa-image") {
            a.taa_image = next();
        } else if (s == "--embedding-size") {
            if (!parse_size(next(), a.embed_width, a.embed_height)) {
                std::cerr << "--embedding-size: expected WxH\n";
                return 2;
            }
        } else if (s == "--md") {
            a.md = next();
        } else {
            std::cerr
                << "usage: afterglow-bench [--size WxH] [--scene-size WxH] [--runs N] "
                   "[--csv out.csv] [--cache dir] [--filter node[,node...]] [--graph-csv out.csv] "
                   "[--configs dir] [--whole-graph-only] [--quick] [--profile G.json "
                   "[--profile-demo]] "
                   "[--warm-start] [--lecture] [--lut-bake] [--long-chain] [--taa [--taa-image "
                   "out.png]] "
                   "[--ssr-temporal] "
                   "[--embedding [--embedding-size WxH] [--md performance.md]]\n";
            return 2;
        }
    }
    try {
        vk::Context ctx;
        vk::ShaderCompiler shaders;
        if (a.embedding) {
            // The CLI beside this binary runs the sequence rows.
            std::error_code ec;
            const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
            const std::string cli = ec ? "" : (self.parent_path() / "afterglow").string();
            std::printf("device: %s\n", ctx.device_description().c_str());
            embedding_section(ctx, shaders, a.embed_width, a.embed_height, a.runs, cli, a.md);
            return 0;
        }
        const Settings& set = a.settings;
        if (a.taa) {
            taa_section(ctx, shaders, set.width, set.height, set.scene_width, set.scene_height,
                        a.runs, a.taa_image);
            return 0;
        }
        if (a.ssr_temporal) {
            ssr_temporal_section(ctx, shaders, set.width, set.height, set.scene_width,
                                 set.scene_height, a.runs);
            return 0;
        }
        if (a.long_chain) {
            long_chains(ctx, nullptr);
            return 0;
        }
        if (a.lecture) {
            lecture_budget(ctx, shaders, a.configs, set.width, set.height, a.runs);
            return 0;
        }
        if (a.lut_bake) {
            lut_bake_section(ctx, shaders, a.configs, set.width, set.height, a.runs);
            return 0;
        }
        if (a.warm) {
            warm_start(ctx, shaders, config::load_file(a.configs + "/default.json"), set.width,
                       set.height, nullptr);
            return 0;
        }
        if (!a.profile.empty()) {
            profile_graph(ctx, shaders, a.profile, set.width, set.height, a.runs, a.on_demo);
            return 0;
        }
        const Image frame = make_test_frame(set.width, set.height);
        std::printf("device: %s\nsize: %ux%u (scene rows %ux%u), %d runs, median of the node's "
                    "passes\n",
                    ctx.device_description().c_str(), set.width, set.height, set.scene_width,
                    set.scene_height, a.runs);
        std::ofstream csv; // not opened for --whole-graph-only: bench.csv stays as it was
        if (a.nodes) csv.open(a.csv);
        csv << "node,setting,default,device,width,height,node_ms_median,node_ms_min,node_ms_max,"
               "passes,frame_ms_median,rmse,max_error,error_unit,group,note,measure,flip_mean,"
               "de2000_p99\n";
        std::printf("%-12s %-52s %9s %9s %11s %11s %9s %9s\n", "node", "setting", "ms", "frame ms",
                    "rmse", "max", "FLIP", "dE00 p99");
        // Rows run node by node; within a node, round-robin (run 1 of every row, then run 2,
        // ...), so a drift of the machine's speed during the benchmark (CPU devices drift by
        // tens of percent over minutes) affects the rows it compares alike.
        const std::vector<Row> all = a.nodes ? rows(set) : std::vector<Row>{};
        for (size_t first = 0; first < all.size();) {
            size_t last = first;
            while (last < all.size() && all[last].node == all[first].node)
                ++last;
            struct Live {
                const Row* row;
                config::SceneInfo scene;
                FrameInputs in;
                std::unique_ptr<Pipeline> pipeline;
                std::vector<double> node_ms, frame_ms;
                size_t passes = 0;
            };
            std::vector<Live> live;
            for (size_t i = first; i < last; ++i) {
                const Row& row = all[i];
                if (!a.filter.empty() && !matches_filter(a.filter, row.node)) continue;
                Live l{&row, {}, {}, nullptr, {}, {}, 0};
                setup(row, set, frame, l.scene, l.in);
                const std::string text = R"({"version":"1.0","passes":[)" + row.pass_json +
                                         R"(],"outputs":{"out":")" + row.output + R"("}})";
                // Unfused: a row times its node's own passes ("fx", "fx.*"), which fusion
                // would merge with their neighbours (the whole-graph section shows fusion).
                l.pipeline = std::make_unique<Pipeline>(
                    ctx, shaders, config::parse(text, "bench:" + row.node), l.scene,
                    graph::CompileOptions{.fusion = false});
                l.pipeline->run(l.in); // warm-up: first dispatches, caches
                live.push_back(std::move(l));
            }
            for (int r = 0; r < a.runs; ++r)
                for (Live& l : live) {
                    if (l.row->max_runs > 0 && r >= l.row->max_runs) continue;
                    l.pipeline->run(l.in);
                    double sum = 0;
                    l.passes = 0;
                    for (const auto& t : l.pipeline->timings())
                        if (t.name == "fx" || t.name.rfind("fx.", 0) == 0) sum += t.ms, ++l.passes;
                    l.node_ms.push_back(sum);
                    l.frame_ms.push_back(l.pipeline->gpu_frame_ms());
                }
            for (Live& l : live) {
                const Row& row = *l.row;
                const Image out = l.pipeline->output("out");
                l.pipeline.reset();
                const std::vector<Measure> measures =
                    row.measure ? row.measure(out) : measure_image_row(row, l.in.color, out);
                const double med = median(l.node_ms);
                for (const Measure& m : measures) {
                    const std::string unit = !m.unit.empty()       ? m.unit
                                             : row.display_encoded ? "8-bit codes"
                                                                   : "linear";
                    // Rows of a group approximate the same truth; the Pareto check compares
                    // their times against all their measures together.
                    const std::string group = row.group.empty() ? row.node : row.group;
                    const std::string setting =
                        m.label.empty() ? row.setting : row.setting + " [" + m.label + "]";
                    std::printf("%-12s %-52s %9.3f %9.3f %11.3g %11.3g %9.3g %9.3g %s\n",
                                row.node.c_str(), setting.c_str(), med, median(l.frame_ms), m.rmse,
                                m.max, m.flip_mean, m.de2000_p99, unit.c_str());
                    std::fflush(stdout);
                    csv << row.node << ",\"" << row.setting << "\","
                        << (row.is_default ? "yes" : "no") << ",\"" << ctx.device_description()
                        << "\"," << l.scene.width << "," << l.scene.height << "," << med << ","
                        << *std::min_element(l.node_ms.begin(), l.node_ms.end()) << ","
                        << *std::max_element(l.node_ms.begin(), l.node_ms.end()) << "," << l.passes
                        << "," << median(l.frame_ms) << "," << m.rmse << "," << m.max << "," << unit
                        << ",\"" << group << "\",\"" << row.note << "\",\"" << m.label << "\","
                        << csv_cell(m.flip_mean) << "," << csv_cell(m.de2000_p99) << "\n";
                }
            }
            first = last;
        }
        if (a.nodes) std::printf("wrote %s\n", a.csv.c_str());
        if (a.whole_graph) {
            whole_graph_section(ctx, shaders, a.graph_csv, a.configs, a.runs, a.quick);
            std::printf("wrote %s\n", a.graph_csv.c_str());
        }
    } catch (const Error& e) {
        std::cerr << "afterglow-bench: error: " << e.what() << "\n";
        return e.exit_code();
    }
    return 0;
}
