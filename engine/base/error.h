#pragma once
// One exception type for everything a user can get wrong or a device can refuse.
// The kind maps to the CLI's exit codes (DESIGN.md): 2 config/arguments, 3 input data,
// 4 device or runtime failure.
#include <stdexcept>
#include <string>

namespace ag {

enum class ErrorKind { Config = 2, InputData = 3, Runtime = 4 };

class Error : public std::runtime_error {
  public:
    Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
    ErrorKind kind() const { return kind_; }
    int exit_code() const { return static_cast<int>(kind_); }

  private:
    ErrorKind kind_;
};

[[noreturn]] inline void fail_config(const std::string& m) {
    throw Error(ErrorKind::Config, m);
}
[[noreturn]] inline void fail_input(const std::string& m) {
    throw Error(ErrorKind::InputData, m);
}
[[noreturn]] inline void fail_runtime(const std::string& m) {
    throw Error(ErrorKind::Runtime, m);
}

} // namespace ag
