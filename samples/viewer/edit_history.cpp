#include "samples/viewer/edit_history.h"

namespace viewer {

void EditHistory::remember(const std::string& text) {
    if (!texts_.empty() && texts_[at_] == text) return;
    if (!texts_.empty()) texts_.resize(at_ + 1);
    texts_.push_back(text);
    at_ = texts_.size() - 1;
}

const std::string* EditHistory::undo_text() const {
    return at_ > 0 ? &texts_[at_ - 1] : nullptr;
}

const std::string* EditHistory::redo_text() const {
    return at_ + 1 < texts_.size() ? &texts_[at_ + 1] : nullptr;
}

} // namespace viewer
