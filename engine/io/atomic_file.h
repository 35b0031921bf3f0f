#pragma once
// Output files appear whole or not at all: the writer fills a temporary file beside the
// target, and only a finished file is renamed onto the target path.
#include <cstddef>
#include <functional>
#include <string>

namespace ag {

// Calls writer(tmp_path) with a fresh temporary path in the same directory as path, then
// renames the temporary file onto path. If the writer throws, the temporary file is removed
// and the exception propagates unchanged; a failing rename throws ag::Error (Runtime) naming
// path. Writers should name `path`, not `tmp_path`, in their own error messages.
void write_file_atomic(const std::string& path,
                       const std::function<void(const std::string& tmp_path)>& writer);

// Writes size bytes atomically, checking every step (open, write, flush, close), so a full
// disk is an ag::Error (Runtime) naming path rather than a silently short file.
void write_file_atomic(const std::string& path, const void* data, size_t size);

} // namespace ag
