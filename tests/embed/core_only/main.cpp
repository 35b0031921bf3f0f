// Plans the shipped default graph for a 64x48 frame: the post-processing API, linked from
// the core component alone (no EXR, no glTF). Prints the number of steps.
#include "engine/pipeline.h"

#include <cstdio>

int main() {
    ag::config::SceneInfo scene;
    scene.width = 64;
    scene.height = 48;
    const ag::graph::Plan plan = ag::plan_for(ag::shipped::load_config("default.json"), scene);
    std::printf("core-only: %zu steps\n", plan.steps.size());
    return plan.steps.empty() ? 1 : 0;
}
