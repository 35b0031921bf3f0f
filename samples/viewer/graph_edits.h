#pragma once
// Structural edits of a graph config, as the viewer's overlay makes them: insert a node of
// any registered type into a chain, remove one, move one up or down its chain, rewire an
// input. Each works on the config alone (GraphSession::edit validates and builds the result,
// keeping the old graph when that fails); each throws ag::Error (Config) for an edit that
// cannot be made, naming the node.
#include "engine/config/config.h"

#include <functional>
#include <set>
#include <string>
#include <vector>

namespace viewer::edits {

// What feeds `id`'s colour: a node's id, or "" for the scene (insert_node's `after` for a
// node inserted before `id`).
std::string colour_feed(const ag::config::GraphConfig& c, const std::string& id);
// A new node of `type` reading `after`'s colour ("" = scene.color), and everything that read
// that colour (the next node, a graph output) now reads the new node's. Its other required
// inputs are wired to the scene slot of the same name where there is one (depth, normal).
// Returns the new node's id: the type's name, numbered if taken.
std::string insert_node(ag::config::GraphConfig& c, const std::string& type,
                        const std::string& after);
// `id`'s readers read what `id` read in its colour slot. Refused while something reads
// another of its outputs (ssao's "ao").
void remove_node(ag::config::GraphConfig& c, const std::string& id);
// Swaps `id` with the node feeding its colour (up) or the one node reading its colour
// (down) in the chain.
void move_up(ag::config::GraphConfig& c, const std::string& id);
void move_down(ag::config::GraphConfig& c, const std::string& id);
// `id`'s input `slot` reads `ref` ("node.slot" or "scene.slot"; the compiler checks it).
void rewire(ag::config::GraphConfig& c, const std::string& id, const std::string& slot,
            const std::string& ref);
// `id` and every node that reads from it, directly or not.
std::set<std::string> downstream(const ag::config::GraphConfig& c, const std::string& id);
// A scripted edit (--edit, for tests): "insert TYPE after|before ID" ("insert TYPE first"),
// "remove ID", "up ID", "down ID", "rewire ID.SLOT REF". Throws ag::Error (Config) on
// anything else, echoing it.
std::function<void(ag::config::GraphConfig&)> parse_edit(const std::string& text);
// What `id`'s inputs may read without a cycle: the scene's slots and every output of each
// node not downstream of `id`.
std::vector<std::string> sources(const ag::config::GraphConfig& c, const std::string& id);

} // namespace viewer::edits
