#include "samples/cli/output_encoding.h"

#include "engine/base/error.h"

namespace ag::cli {

std::optional<ColourEncoding> output_encoding(const config::GraphConfig& graph,
                                              const std::string& name) {
    for (const auto& [output, ref] : graph.outputs) {
        if (output != name) continue;
        const config::NodeDesc* node = graph.find(ref.substr(0, ref.find('.')));
        if (!node || !node->enabled || node->type != "gamma" ||
            node->params.value("direction", "encode") != "encode")
            return std::nullopt;
        const std::string curve = node->params.value("curve", "srgb");
        const std::string primaries = node->params.value("primaries", "auto");
        ColourEncoding e;
        e.transfer = curve == "pq"      ? Transfer::Pq
                     : curve == "hlg"   ? Transfer::Hlg
                     : curve == "scrgb" ? Transfer::Linear
                     : curve == "power" ? Transfer::Power
                                        : Transfer::Srgb;
        // The gamma node's rule for "auto": BT.2020 for PQ and HLG.
        e.primaries = primaries == "bt2020" || (primaries == "auto" && is_hdr(e))
                          ? Primaries::Bt2020
                          : Primaries::Bt709;
        e.gamma = node->params.value("gamma", 2.2);
        if (e.transfer == Transfer::Linear) e.white_nits = 80; // scRGB's 1.0
        if (is_hdr(e)) e.peak_nits = node->params.value("peak_nits", 1000.0);
        return e;
    }
    return std::nullopt;
}

std::vector<OutputFile> with_encodings(std::vector<OutputFile> files,
                                       const config::GraphConfig& graph) {
    for (OutputFile& f : files) {
        if (f.outputs.size() == 1) f.colour = output_encoding(graph, f.outputs.front());
        // Refused before anything renders, not when the frame is written.
        if (!f.exr && f.colour && f.colour->transfer == Transfer::Linear)
            fail_config("--output " + f.path + ": output '" + f.outputs.front() +
                        "' is scRGB (linear, extended range), which a PNG cannot hold; write "
                        "an .exr");
    }
    return files;
}

} // namespace ag::cli
