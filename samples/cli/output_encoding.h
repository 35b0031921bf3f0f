#pragma once
// The colour encoding of a graph output, read from the node that writes it: a gamma node
// (encode) says its curve and primaries, which the PNG/EXR writers record as metadata.
#include "engine/config/config.h"
#include "engine/io/colour_encoding.h"
#include "samples/cli/outputs.h"

#include <optional>
#include <string>

namespace ag::cli {

// The encoding of output `name` (a config output name); nullopt when no enabled gamma node
// encodes it (the file is then written as before: 8-bit PNG, EXR without chromaticities).
std::optional<ColourEncoding> output_encoding(const config::GraphConfig& graph,
                                              const std::string& name);

// files with OutputFile::colour set for each single-output file whose output is encoded.
std::vector<OutputFile> with_encodings(std::vector<OutputFile> files,
                                       const config::GraphConfig& graph);

} // namespace ag::cli
