#pragma once
// Runs f, expects an ag::Error of kind InputData, and returns its message (for the tests of
// files and formats that check what a bad input is told).
#include "engine/base/error.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>

namespace ag::test {

inline std::string input_error(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        EXPECT_EQ(int(e.kind()), int(ErrorKind::InputData)) << e.what();
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "expected ag::Error, got another exception: " << e.what();
        return e.what();
    }
    ADD_FAILURE() << "expected ag::Error, nothing was thrown";
    return {};
}

} // namespace ag::test
