#include "engine/io/atomic_file.h"

#include "engine/base/echo.h"
#include "engine/base/error.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <random>
#include <sys/stat.h>
#include <system_error>
#include <unistd.h>

namespace ag {

namespace {

std::string random_suffix() {
    static thread_local std::mt19937_64 rng{std::random_device{}() ^ (uint64_t(::getpid()) << 32)};
    static const char* alphabet = "abcdefghijklmnopqrstuvwxyz0123456789";
    std::string s(8, 'x');
    for (char& c : s)
        c = alphabet[rng() % 36];
    return s;
}

} // namespace

void write_file_atomic(const std::string& path, const std::function<void(int fd)>& writer) {
    const std::string name = config::echo(path);
    struct stat st {};
    const bool exists = ::lstat(path.c_str(), &st) == 0;
    if (exists && !S_ISREG(st.st_mode) && !S_ISLNK(st.st_mode))
        fail_runtime(name + ": exists and is not a regular file (a device, FIFO or directory); "
                            "afterglow replaces outputs whole and will not replace that");
    // Same directory as the target so the rename never crosses a file system.
    std::filesystem::path dir = std::filesystem::path(path).parent_path();
    const std::string prefix = dir.empty() ? std::string() : dir.string() + "/";
    std::string tmp;
    int fd = -1;
    for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
        tmp = prefix + ".ag-" + random_suffix();
        fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
        if (fd < 0 && errno != EEXIST)
            fail_runtime(name + ": cannot create the file: " + std::strerror(errno));
    }
    if (fd < 0) fail_runtime(name + ": cannot create a temporary file beside it");
    try {
        // A replaced file keeps its permission bits (the temporary file has the umask's).
        if (exists && S_ISREG(st.st_mode) && ::fchmod(fd, st.st_mode & 07777) != 0)
            fail_runtime(name + ": cannot keep the file's mode: " + std::strerror(errno));
        writer(fd);
    } catch (...) {
        ::close(fd);
        ::unlink(tmp.c_str()); // best effort; the writer's error matters more
        throw;
    }
    // close can report a deferred write error (NFS, quotas): it counts.
    if (::close(fd) != 0) {
        const int err = errno;
        ::unlink(tmp.c_str());
        fail_runtime(name + ": cannot write the file: " + std::strerror(err));
    }
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
        const int err = errno;
        ::unlink(tmp.c_str());
        fail_runtime(name + ": cannot move the finished file into place: " + std::strerror(err));
    }
}

void write_file_atomic(const std::string& path, const void* data, size_t size, bool durable) {
    write_file_atomic(path, [&](int fd) {
        const char* p = static_cast<const char*>(data);
        for (size_t left = size; left > 0;) {
            const ssize_t n = ::write(fd, p, left);
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0)
                fail_runtime(config::echo(path) +
                             ": cannot write the file: " + std::strerror(n < 0 ? errno : ENOSPC));
            p += n;
            left -= size_t(n);
        }
        if (durable && ::fsync(fd) != 0)
            fail_runtime(config::echo(path) + ": cannot write the file: " + std::strerror(errno));
    });
}

} // namespace ag
