#pragma once
// Every line the viewer prints goes through the CLI's escaping (engine/base/echo.h): file
// names, EXR channel names, glTF URIs and the errors that quote them come from files, and
// an ESC among them would set the terminal's title or clear its screen.
#include "engine/base/echo.h"

#include <ostream>
#include <string>

inline void print_line(std::ostream& os, const std::string& line) {
    os << ag::config::printable_message(line) << std::endl;
}
