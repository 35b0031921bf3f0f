#pragma once
// Where each of a graph's outputs goes: `--output PATH` (a single-output graph, or one
// multi-layer .exr with a layer per output) or `--output name=PATH` per output. Every
// output is written; one left without a file is an error, never a silent drop.
#include "engine/io/colour_encoding.h"
#include "engine/io/image.h"
#include "samples/cli/frame_range.h"

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace ag::cli {

struct OutputFile {
    std::string path;                  // as given (may hold a frame token)
    std::optional<FramePattern> frame; // its frame token
    std::vector<std::string> outputs;  // graph outputs in it: one, or all as layers
    bool exr = false;
    // What the values mean (output_encoding.h): PNG colour chunks (16 bits for PQ, HLG and
    // BT.2020), EXR chromaticities. Unset: 8-bit PNG, EXR without them.
    std::optional<ColourEncoding> colour;
    std::string path_for(int64_t frame_number) const;
};

// Checks the --output values against the graph's output names (in config order) and
// whether a frame token is needed (multi_frame). Throws ag::Error (Config): a bad
// extension, an unknown or repeated output name, an output left without a file, a PNG
// asked to hold several outputs, two files on one path, or no frame token in a
// multi-frame sequence.
std::vector<OutputFile> plan_outputs(const std::vector<std::string>& values,
                                     const std::vector<std::string>& graph_outputs,
                                     bool multi_frame);

// Writes one frame's files (each atomically). images: graph output name → pixels.
// Returns the paths written.
std::vector<std::string> write_outputs(const std::vector<OutputFile>& files, int64_t frame,
                                       const std::map<std::string, Image>& images);

// True if every file of the frame exists and reads back whole (for --resume).
bool outputs_complete(const std::vector<OutputFile>& files, int64_t frame);

} // namespace ag::cli
