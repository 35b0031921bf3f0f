#include "samples/cli/outputs.h"

#include "engine/config/config.h"
#include "engine/base/error.h"
#include "engine/io/exr.h"
#include "engine/io/exr_layers.h"
#include "engine/io/png.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <set>

namespace fs = std::filesystem;

namespace ag::cli {

namespace {

std::string extension(const std::string& path) {
    std::string e = fs::path(path).extension().string();
    for (char& c : e)
        c = char(std::tolower(static_cast<unsigned char>(c)));
    return e;
}

bool is_identifier(const std::string& s) {
    if (s.empty()) return false;
    for (char c : s)
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') return false;
    return true;
}

std::string joined(const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& x : v)
        s += (s.empty() ? "" : ", ") + x;
    return s;
}

} // namespace

std::string OutputFile::path_for(int64_t frame_number) const {
    return frame ? frame_path(*frame, frame_number) : path;
}

std::vector<OutputFile> plan_outputs(const std::vector<std::string>& values,
                                     const std::vector<std::string>& graph_outputs,
                                     bool multi_frame) {
    if (values.empty()) fail_config("run: --output out.png|out.exr is required");
    std::vector<OutputFile> files;
    std::vector<std::string> named, plain;
    for (const std::string& v : values) {
        const size_t eq = v.find('=');
        OutputFile f;
        if (eq != std::string::npos && is_identifier(v.substr(0, eq))) {
            const std::string name = v.substr(0, eq);
            if (std::find(graph_outputs.begin(), graph_outputs.end(), name) == graph_outputs.end())
                fail_config("--output " + v + ": the graph has no output '" + name + "'" +
                            config::nearest(name, graph_outputs) +
                            " (its outputs: " + joined(graph_outputs) + ")");
            if (std::find(named.begin(), named.end(), name) != named.end())
                fail_config("--output " + v + ": output '" + name + "' is given twice");
            named.push_back(name);
            f.path = v.substr(eq + 1);
            f.outputs = {name};
        } else {
            plain.push_back(v);
            f.path = v;
            f.outputs = graph_outputs;
        }
        const std::string ext = extension(f.path);
        if (ext != ".png" && ext != ".exr")
            fail_config("--output " + v + ": expected a .png or .exr file");
        f.exr = ext == ".exr";
        f.frame = find_frame_token(f.path, "--output");
        if (multi_frame && !f.frame)
            fail_config("--output " + v +
                        ": a sequence of frames needs a frame token in the output path "
                        "(e.g. out/final.####.png or out/final.%04d.png)");
        files.push_back(std::move(f));
    }
    if (!plain.empty() && (plain.size() > 1 || !named.empty()))
        fail_config("--output " + plain.back() +
                    ": give either one --output PATH, or one --output name=PATH per graph output "
                    "(" +
                    joined(graph_outputs) + ")");
    if (!plain.empty() && graph_outputs.size() > 1 && !files.front().exr)
        fail_config("--output " + plain.front() + ": the graph has " +
                    std::to_string(graph_outputs.size()) + " outputs (" + joined(graph_outputs) +
                    ") and a PNG holds one: write one .exr with a layer per output, or name "
                    "each (--output " +
                    graph_outputs[0] + "=" + graph_outputs[0] + ".png --output " +
                    graph_outputs[1] + "=...)");
    if (plain.empty())
        for (const std::string& o : graph_outputs)
            if (std::find(named.begin(), named.end(), o) == named.end())
                fail_config("graph output '" + o + "' would not be written: add --output " + o +
                            "=PATH (every output of the graph is written)");
    std::set<std::string> paths;
    for (const OutputFile& f : files)
        if (!paths.insert(fs::absolute(f.path).lexically_normal().string()).second)
            fail_config("--output " + f.path + ": two outputs would be written to one file");
    return files;
}

std::vector<std::string> write_outputs(const std::vector<OutputFile>& files, int64_t frame,
                                       const std::map<std::string, Image>& images) {
    std::vector<std::string> written;
    for (const OutputFile& f : files) {
        const std::string path = f.path_for(frame);
        if (const fs::path dir = fs::path(path).parent_path(); !dir.empty()) {
            std::error_code ec;
            fs::create_directories(dir, ec); // a failure shows as the writer's error
        }
        if (f.outputs.size() == 1) {
            const Image& img = images.at(f.outputs.front());
            const ColourEncoding* colour = f.colour ? &*f.colour : nullptr;
            if (f.exr)
                write_exr(path, img, true, colour);
            else if (colour && (is_hdr(*colour) || colour->primaries == Primaries::Bt2020))
                write_png(path, img, *colour); // 16-bit with cICP/cHRM/gAMA
            else
                write_png(path, img);
        } else {
            std::vector<ExrLayer> layers;
            for (const std::string& o : f.outputs)
                layers.push_back({o, images.at(o)});
            write_exr_layers(path, layers, true);
        }
        written.push_back(path);
    }
    return written;
}

bool outputs_complete(const std::vector<OutputFile>& files, int64_t frame) {
    for (const OutputFile& f : files) {
        const std::string path = f.path_for(frame);
        std::error_code ec;
        if (!fs::is_regular_file(path, ec)) return false;
        // Files are renamed into place whole, so one that exists is complete unless
        // something else wrote it: read it back to be sure.
        try {
            if (f.exr)
                read_exr(path);
            else
                read_png(path);
        } catch (const Error&) {
            return false;
        }
    }
    return true;
}

} // namespace ag::cli
