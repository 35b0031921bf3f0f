#pragma once
// `afterglow lut embed | extract`: the lecture's identity colour-cube workflow.
//
//   afterglow lut embed --input shot.png | --size WxH --output shot_with_strip.png
//                       [--lut-size 16|32]
//   (grade shot_with_strip.png in any photo editor: global colour operations only)
//   afterglow lut extract --input graded.png --output grade.cube
//
// The strip sits in the top-left corner: row 0 is a marker row (black and white pixels
// carrying a magic code and the cube size, readable after any grade that keeps white
// brighter than black), rows 1..N hold N slices of N x N side by side: red along x within
// a slice, green along y, blue from slice to slice. The values are the PNG's codes, so the
// extracted .cube maps sRGB-encoded colour to sRGB-encoded colour: color_grade's
// "shaper": "srgb".
namespace ag::cli {

// argv[0] is the program, argv[1] "lut". Returns the exit code; throws ag::Error
// (Config for bad arguments, InputData for unusable images) like the other commands.
int lut_command(int argc, char** argv);

// Usage lines for the CLI's help text.
extern const char* const kLutUsage;

} // namespace ag::cli
