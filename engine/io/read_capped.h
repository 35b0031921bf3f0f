#pragma once
// Reading a whole input file with a stated size cap, so an endless or huge input
// (/dev/zero, a FIFO, a 10 GB file named by mistake) ends with one message instead of
// growing until the allocator gives up.
#include "engine/base/error.h"

#include <cstddef>
#include <string>

namespace ag {

// The caps the loaders state (docs/scene-input.md, docs/graph-format.md).
constexpr size_t kMaxConfigBytes = size_t(64) << 20; // graph configs: 64 MiB
constexpr size_t kMaxSceneBytes = size_t(1) << 30;   // glTF / GLB scenes: 1 GiB
constexpr size_t kMaxCameraBytes = size_t(64) << 10; // camera files: 64 KiB

// The file's bytes. A regular file larger than max_bytes is refused from its size before
// anything is read; any other file (a device, a FIFO) is read up to max_bytes + 1 and
// refused when it has more. Failures throw ag::Error of `kind` naming path; `what` names
// the kind of file ("graph config").
std::string read_file_capped(const std::string& path, size_t max_bytes, const std::string& what,
                             ErrorKind kind);

} // namespace ag
