#pragma once
// Runs f, expects an ag::Error (of a given kind; input_error: InputData) and returns its
// message, for the tests that check what a bad input is told.
#include "engine/base/error.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>

namespace ag::test {

// Runs f, expects an ag::Error of the given kind, and returns its message.
inline std::string error_of(const std::function<void()>& f, ErrorKind kind) {
    try {
        f();
    } catch (const Error& e) {
        EXPECT_EQ(int(e.kind()), int(kind)) << e.what();
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "expected ag::Error, got another exception: " << e.what();
        return e.what();
    }
    ADD_FAILURE() << "expected ag::Error, nothing was thrown";
    return {};
}

inline std::string input_error(const std::function<void()>& f) {
    return error_of(f, ErrorKind::InputData);
}

} // namespace ag::test
