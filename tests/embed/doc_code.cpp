// docs/embedding.md's code, extracted so the build compiles it (issue 24): the blocks fenced
// as `cpp walkthrough`, joined in order, are one program (walkthrough.cpp, which ctest runs);
// each `cpp fragment` becomes the body of a function of its own (fragments.cpp, compiled but
// not linked), which sees `ctx`, `shaders`, `scene` and `embed` and the names declared below.
// Any other C++ block is an error naming the doc's line: every example in the doc compiles.
// `#line` directives make a compiler error name the doc's line, not the generated file's.
//
//   afterglow_doc_code docs/embedding.md OUT_DIR
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

namespace {

// What a fragment may use besides its parameters: the host's own node type.
const char* kFragmentPrelude = R"(#include "engine/config/config.h"
#include "engine/nodes/registry.h"
#include "engine/pipeline.h"

ag::nodes::NodeType my_node_type(); // a host's own node type (engine/nodes/node.h)
)";

bool write(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    out.close();
    if (out) return true;
    std::cerr << "afterglow_doc_code: cannot write " << path << "\n";
    return false;
}

} // namespace

int main(int argc, char** argv) {
    if (argc != 3) {
        std::cerr << "usage: afterglow_doc_code DOC.md OUT_DIR\n";
        return 2;
    }
    const std::string doc = argv[1], out_dir = argv[2];
    std::ifstream in(doc);
    if (!in) {
        std::cerr << "afterglow_doc_code: cannot read " << doc << "\n";
        return 3;
    }
    std::string walkthrough, fragments = kFragmentPrelude;
    enum class Block { None, Walkthrough, Fragment, Other } block = Block::None;
    size_t line_number = 0, walkthrough_blocks = 0, fragment_blocks = 0;
    for (std::string line; std::getline(in, line);) {
        ++line_number;
        const std::string at = "#line " + std::to_string(line_number + 1) + " \"" + doc + "\"\n";
        if (block == Block::None) {
            if (line == "```cpp walkthrough") {
                block = Block::Walkthrough;
                walkthrough += at;
                ++walkthrough_blocks;
            } else if (line == "```cpp fragment") {
                block = Block::Fragment;
                fragments += "\n[[maybe_unused]] static void fragment_" +
                             std::to_string(++fragment_blocks) +
                             "([[maybe_unused]] ag::vk::Context& ctx, [[maybe_unused]] "
                             "ag::vk::ShaderCompiler& shaders, [[maybe_unused]] const "
                             "ag::config::SceneInfo& scene, [[maybe_unused]] ag::EmbedOptions& "
                             "embed) {\n" +
                             at;
            } else if (line.rfind("```c", 0) == 0 && line.find("cmake") == std::string::npos) {
                std::cerr << doc << ":" << line_number << ": a C/C++ block that is neither "
                          << "`cpp walkthrough` nor `cpp fragment`: every example of the doc "
                             "is compiled\n";
                return 3;
            } else if (line.rfind("```", 0) == 0) {
                block = Block::Other; // cmake, sh, plain text: not compiled
            }
            continue;
        }
        if (line == "```") {
            if (block == Block::Fragment) fragments += "}\n";
            block = Block::None;
            continue;
        }
        if (block == Block::Walkthrough) walkthrough += line + "\n";
        if (block == Block::Fragment) fragments += line + "\n";
    }
    if (block != Block::None) {
        std::cerr << doc << ": a code block is not closed\n";
        return 3;
    }
    if (walkthrough_blocks == 0) {
        std::cerr << doc << ": no `cpp walkthrough` block\n";
        return 3;
    }
    if (!write(out_dir + "/walkthrough.cpp", walkthrough) ||
        !write(out_dir + "/fragments.cpp", fragments))
        return 4;
    std::printf("%s: %zu walkthrough blocks, %zu fragments\n", doc.c_str(), walkthrough_blocks,
                fragment_blocks);
    return 0;
}
