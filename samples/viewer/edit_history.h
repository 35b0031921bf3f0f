#pragma once
// Undo/redo of the viewer's graph: every config that was built (an edit, a reset, a hot
// reload, a preset) as its JSON text, the text a save writes, so undoing back to the first
// entry and saving gives the first graph's file byte for byte.
#include <cstddef>
#include <string>
#include <vector>

namespace viewer {

class EditHistory {
  public:
    // The config now built: a new entry after the current one (dropping any redo), unless it
    // is the current one's text (a rebuild for a resize, an edit that changed nothing).
    void remember(const std::string& text);
    // The text to build for an undo / a redo, or null at either end; the step is taken only
    // by moved(), once that text has built.
    const std::string* undo_text() const;
    const std::string* redo_text() const;
    void moved(int step) { at_ = size_t(int(at_) + step); }
    const std::string* current() const { return texts_.empty() ? nullptr : &texts_[at_]; }
    size_t size() const { return texts_.size(); }
    size_t position() const { return at_; } // texts_[at_] is the current config

  private:
    std::vector<std::string> texts_;
    size_t at_ = 0;
};

} // namespace viewer
