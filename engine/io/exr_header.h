#pragma once
// The attribute sizes of an EXR header checked against the file before OpenEXR reads it:
// OpenEXR allocates the size an attribute claims before it reads the value, so a 332-byte
// file whose string attribute claims 2^31-1 bytes cost 2 GB and 5-7 s before failing.
#include <cstdint>
#include <string>

namespace ag {

// Walks every header (all parts of a multi-part file) attribute by attribute (name, type,
// size, value; the layout of the OpenEXR file format's "Header" section), stepping over
// each value as OpenEXR 3.1 reads it (fixed-size types and chlists by their layout, the
// rest by the size field), and throws ag::Error (InputData) "<path>: header attribute
// '<name>' (<type>) claims N bytes, but the file has M bytes after it" at the first whose
// value (or preview image) would run past the end of the file. Reads names (at most 256
// bytes each) and a preview's size only, and seeks over the values. What is not an EXR or
// malformed otherwise is left to OpenEXR, whose messages say what.
void check_exr_header_sizes(const std::string& path, uint64_t file_bytes);

} // namespace ag
