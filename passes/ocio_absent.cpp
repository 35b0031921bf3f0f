// The ocio node's backend in a build without OpenColorIO (passes/ocio_backend.h): the node
// type stays registered, so configs naming it still validate and the docs list it, and
// building one is this error.
#include "passes/ocio_backend.h"

#include "engine/base/error.h"

namespace ag::nodes {

OcioProgram ocio_program(const OcioRequest& r) {
    fail_config("pass '" + r.pass +
                "': afterglow was built without OpenColorIO; install libopencolorio-dev and "
                "rebuild");
}

std::string ocio_version() {
    return "";
}

} // namespace ag::nodes
