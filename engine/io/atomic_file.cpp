#include "engine/io/atomic_file.h"

#include "engine/error.h"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#ifdef _WIN32
#include <process.h>
#define AG_GETPID _getpid
#else
#include <unistd.h>
#define AG_GETPID getpid
#endif

namespace ag {

void write_file_atomic(const std::string& path,
                       const std::function<void(const std::string& tmp_path)>& writer) {
    // Same directory as the target so the rename never crosses a file system; pid and
    // counter keep concurrent writers (threads or processes) off each other's files.
    static std::atomic<unsigned long long> counter{0};
    const std::string tmp =
        path + ".tmp-" + std::to_string(AG_GETPID()) + "-" + std::to_string(counter.fetch_add(1));
    std::error_code ec;
    try {
        writer(tmp);
    } catch (...) {
        std::filesystem::remove(tmp, ec); // best effort; the writer's error matters more
        throw;
    }
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::error_code ignored;
        std::filesystem::remove(tmp, ignored);
        fail_runtime(path + ": cannot move the finished file into place: " + ec.message());
    }
}

void write_file_atomic(const std::string& path, const void* data, size_t size) {
    write_file_atomic(path, [&](const std::string& tmp) {
        std::FILE* f = std::fopen(tmp.c_str(), "wb");
        if (!f) fail_runtime(path + ": cannot create the file: " + std::strerror(errno));
        const bool wrote = std::fwrite(data, 1, size, f) == size && std::fflush(f) == 0;
        const int err = errno;
        // fclose can report a deferred write error too, so both results count.
        const bool closed = std::fclose(f) == 0;
        if (!wrote || !closed)
            fail_runtime(path + ": cannot write the file: " + std::strerror(wrote ? errno : err));
    });
}

} // namespace ag
