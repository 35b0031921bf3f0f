#include "engine/io/read_capped.h"

#include "engine/base/echo.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sys/stat.h>

namespace ag {

namespace {

std::string size_text(size_t bytes) {
    if (bytes >= (size_t(1) << 30) && bytes % (size_t(1) << 30) == 0)
        return std::to_string(bytes >> 30) + " GiB";
    if (bytes >= (size_t(1) << 20) && bytes % (size_t(1) << 20) == 0)
        return std::to_string(bytes >> 20) + " MiB";
    if (bytes >= (size_t(1) << 10) && bytes % (size_t(1) << 10) == 0)
        return std::to_string(bytes >> 10) + " KiB";
    return std::to_string(bytes) + " bytes";
}

} // namespace

std::string read_file_capped(const std::string& path, size_t max_bytes, const std::string& what,
                             ErrorKind kind) {
    const std::string name = config::echo(path);
    const auto fail = [&](const std::string& m) { throw Error(kind, name + ": " + m); };
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0)
        fail("cannot open the " + what + ": " + std::strerror(errno));
    if (S_ISDIR(st.st_mode)) fail("is a directory, not a " + what);
    const std::string too_big =
        "larger than the " + size_text(max_bytes) + " a " + what + " may have";
    if (S_ISREG(st.st_mode) && uint64_t(st.st_size) > max_bytes)
        fail(too_big + " (" + std::to_string(st.st_size) + " bytes)");
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) fail("cannot open the " + what + ": " + std::strerror(errno));
    std::string text;
    char buf[1 << 16];
    for (;;) {
        const size_t n = std::fread(buf, 1, sizeof buf, f);
        text.append(buf, n);
        if (text.size() > max_bytes) {
            std::fclose(f);
            fail(too_big);
        }
        if (n < sizeof buf) break;
    }
    const bool bad = std::ferror(f) != 0;
    const int err = errno;
    std::fclose(f);
    if (bad) fail("cannot read the " + what + ": " + std::strerror(err));
    return text;
}

} // namespace ag
