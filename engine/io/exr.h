#pragma once
// OpenEXR frames in and out, and the mapping from a file's channel names to the engine's
// scene inputs (colour, depth, normals). No OpenEXR types appear here: the engine links
// OpenEXR privately.
#include "engine/io/colour_encoding.h"
#include "engine/io/image.h"

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace ag {

// Every channel of a file (or, read for a mapping, every channel it uses), as float, at
// full resolution. Pixel (0,0) is the top-left of the data window; width and height are
// the data window's.
struct ExrFrame {
    uint32_t width = 0;
    uint32_t height = 0;
    std::vector<std::string> channel_names;             // in the file's (alphabetical) order
    std::map<std::string, std::vector<float>> channels; // each width*height, row-major
};

// Reads any channel names; half, float and uint channels become float; subsampled channels
// are expanded to full resolution by repeating samples. Multi-part files: part 0 only.
// Every failure (missing, not an EXR, truncated, corrupt, deep, empty, larger than 16384
// per side or 2^28 pixels) throws ag::Error (InputData) with the message "<path>: <what>".
ExrFrame read_exr(const std::string& path);

// The scene inputs found in a frame.
struct SceneFrame {
    Image color;                      // 4 channels, linear; missing alpha is 1
    std::optional<Image> depth;       // 1 channel, metres as stored (Blender's 1e10 sky kept)
    std::optional<Image> normal;      // 4 channels: x, y, z, 0
    std::string mapping;              // which channels were used, for the user to read
    bool normals_world_space = false; // true for Blender's Normal pass
};

// Channel names the user chose (the CLI's --channels). Empty members are chosen
// automatically.
struct ChannelOverrides {
    std::vector<std::string> color;  // 3 or 4 names (R, G, B[, A])
    std::string depth;               // 1 name
    std::vector<std::string> normal; // 3 names (X, Y, Z)
    std::vector<std::string> motion; // 2 names (x, y); found and read by exr_layers.h
};

// Chooses channels, first fit wins: user overrides; plain R,G,B[,A] (+Z, +N.X/N.Y/N.Z or
// normal.X/Y/Z); Blender multilayer <Layer>.Combined.R/G/B[/A] (+<Layer>.Depth.Z,
// +<Layer>.Normal.X/Y/Z, world space), first layer in name order; Nuke rgba.red/green/blue
// [/alpha] (+depth.Z); a single Y channel as grey. Overrides replace only the slots they
// name. A missing named channel or no colour at all throws ag::Error (InputData) listing
// the channels the file has; a wrong number of override names throws ag::Error (Config).
SceneFrame map_exr_channels(const ExrFrame& f, const std::string& path,
                            const ChannelOverrides& ov = {});

// The channels map_exr_channels would read from a file with these channel names (it
// decides from the names alone); its errors are map_exr_channels' (they list `names`).
std::set<std::string> exr_channels_mapped(const std::vector<std::string>& names,
                                          const std::string& path, const ChannelOverrides& ov = {});

// read_exr for map_exr_channels(..., ov): only the channels that mapping reads are
// allocated and decoded, and only they count against the size limits (a file's other
// layers and AOVs cost nothing). A mapping error is thrown before any pixel is read.
ExrFrame read_exr(const std::string& path, const ChannelOverrides& ov);

// Writes 1, 3 or 4 channels as Y / R,G,B / R,G,B,A, half or float, ZIP compressed,
// atomically. Failures throw ag::Error (Runtime) naming path. With `colour`, the header
// carries the standard chromaticities attribute of its primaries and, for linear values of
// a known white (scRGB: 80 cd/m²), whiteLuminance; EXR has no attribute for a transfer curve.
void write_exr(const std::string& path, const Image& img, bool half = true,
               const ColourEncoding* colour = nullptr);

// Writes arbitrary named channels, each w*h floats, row-major, top row first.
void write_exr_channels(const std::string& path, uint32_t w, uint32_t h,
                        const std::map<std::string, std::vector<float>>& channels, bool half,
                        const ColourEncoding* colour = nullptr);

} // namespace ag
