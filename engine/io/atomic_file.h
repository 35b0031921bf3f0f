#pragma once
// Output files appear whole or not at all: the bytes go to a temporary file created
// exclusively beside the target, and only a finished file is renamed onto the target path.
//
// The temporary file is ".ag-XXXXXXXX" (random) in the target's directory, opened with
// O_CREAT|O_EXCL|O_NOFOLLOW: a file or symlink planted at that name is never opened or
// written through (another name is tried), and the name is short, so every output name a
// file system accepts (up to 255 bytes) works.
//
// Outputs that exist already: a regular file is replaced and the new file gets its
// permission bits (a 0600 output stays 0600); a symlink is replaced by a
// plain file (the link itself, never the file it points to); anything else (a device
// such as /dev/null, a FIFO, a socket, a directory) is refused before anything is written,
// because renaming over it would replace the device node.
#include <cstddef>
#include <functional>
#include <string>

namespace ag {

// Creates the temporary file, calls writer(fd) to fill it (writer must not close fd),
// checks close (no fsync unless asked for, below), then renames it onto path. If the writer throws,
// the temporary file is removed and the exception propagates unchanged; every other failure throws
// ag::Error (Runtime) naming path.
void write_file_atomic(const std::string& path, const std::function<void(int fd)>& writer);

// Writes size bytes atomically, checking every write, so a full disk is an ag::Error
// (Runtime) naming path rather than a silently short file. durable: fsync before the
// rename, so a crash cannot leave an empty file under the final name (caches that later
// runs trust; frames of a sequence skip it for speed, --resume reads them back anyway).
void write_file_atomic(const std::string& path, const void* data, size_t size,
                       bool durable = false);

} // namespace ag
