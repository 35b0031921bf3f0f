#pragma once
// Several images in one OpenEXR file, one layer each: the layer.channel naming of
// OpenEXR's single-part layers ("final.R", "final.G", "ao.Y"), which Blender's and
// oiiotool's readers group back into layers (oiiotool --ch final.R,final.G,...).
#include "engine/io/exr.h"
#include "engine/io/image.h"

#include <map>
#include <optional>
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

// Motion vectors in a file, as the `motion` scene slot wants them (docs/scene-input.md:
// pixels, x right, y down, from this frame's pixel to where the surface was in the previous
// frame). Found from the channel names alone, so read_exr decodes only these two:
//   Blender's Vector pass, <layer>.Vector.X/Y/Z/W (first layer in name order). Cycles
//     writes (previous - current, current - next) raster positions in pixels, raster y up
//     (Blender's images are bottom-up; its EXR writer flips the rows, not the values):
//     Cycles' primitive_motion_vector, intern/cycles/kernel/geom/primitive.h. So
//     motion = (X, -Y); Z and W (towards the next frame) are not read.
//   Nuke's backward.u/v (current to previous, pixels, y up: Nuke's origin is bottom left):
//     motion = (u, -v); with only forward.u/v (current to next) the constant-velocity
//     guess motion = (-u, v), which the description says.
//   Two names the user gives (--channels motion=X,Y): read as Blender's or Nuke's when
//     they are those passes' channels (as the CLI's world-space normals), else as already
//     in the slot's convention.
struct MotionChannels {
    std::string x, y;        // the channels read
    float sx = 1, sy = 1;    // motion = (sx * x, sy * y)
    std::string description; // for the user: which channels, which convention
};
std::optional<MotionChannels> find_motion_channels(const std::vector<std::string>& names,
                                                   const std::vector<std::string>& chosen = {});
// The slot image (4 channels: x, y, 0, 1; .w = 1: every pixel has a previous position).
// A channel missing from `frame` or a value that is not finite (NaN, Inf) throws ag::Error
// (InputData) naming path, the channel and the pixel: motion feeds reprojected history,
// where one NaN spreads over every later frame, so it is refused, not patched.
Image motion_image(const ExrFrame& frame, const std::string& path, const MotionChannels& m);

// The layers of a frame read with read_exr: channels "L.X" grouped by L, in R, G, B, A
// (or Y) order. Channels without a layer prefix are skipped.
std::map<std::string, Image> exr_layers(const ExrFrame& frame);

} // namespace ag
