#pragma once
// Several images in one OpenEXR file, one layer each: the layer.channel naming of
// OpenEXR's single-part layers ("final.R", "final.G", "ao.Y"), which Blender's and
// oiiotool's readers group back into layers (oiiotool --ch final.R,final.G,...).
#include "engine/io/exr.h"
#include "engine/io/image.h"

#include <map>
#include <string>
#include <vector>

namespace ag {

struct ExrLayer {
    std::string name; // no '.', unique within a file
    Image image;      // 1 channel (Y), 3 (R,G,B) or 4 (R,G,B,A)
};

// Writes every layer into one file, atomically (whole or not at all). All layers must have
// one size (a single data window): otherwise, a bad layer name, a duplicate or an
// unsupported channel count, ag::Error (Config) naming path and the layer. Write failures
// throw ag::Error (Runtime) naming path.
void write_exr_layers(const std::string& path, const std::vector<ExrLayer>& layers,
                      bool half = true);

// The layers of a frame read with read_exr: channels "L.X" grouped by L, in R, G, B, A
// (or Y) order. Channels without a layer prefix are skipped.
std::map<std::string, Image> exr_layers(const ExrFrame& frame);

} // namespace ag
