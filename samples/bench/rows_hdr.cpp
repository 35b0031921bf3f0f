// Rows of the HDR nodes: the copy baseline, exposure, tonemap, gamma.
#include "rows.h"
#include "support/reference.h"

#include <algorithm>

namespace ag::bench {

void hdr_rows(std::vector<Row>& r, const Settings&) {
    auto copy = [](const double in[3], double out[3]) {
        for (int i = 0; i < 3; ++i)
            out[i] = in[i];
    };
    r.push_back({"copy", "exposure 0 EV (baseline: one full-resolution pass)",
                 R"({"id":"fx","type":"exposure","inputs":{"color":"scene.color"}})", copy, false,
                 false});
    r.push_back(
        {"exposure", "fixed +1 EV",
         R"({"id":"fx","type":"exposure","inputs":{"color":"scene.color"},"params":{"compensation_ev":1}})",
         [](const double in[3], double out[3]) {
             for (int i = 0; i < 3; ++i)
                 out[i] = std::min(in[i] * 2.0, 65504.0);
         },
         false, true});
    r.push_back(
        {"tonemap", "aces",
         R"({"id":"fx","type":"tonemap","inputs":{"color":"scene.color"},"params":{"operator":"aces"}})",
         [](const double in[3], double out[3]) { ref::aces_fitted(in, out); }, false, true});
    r.push_back({"gamma", "srgb", R"({"id":"fx","type":"gamma","inputs":{"color":"scene.color"}})",
                 [](const double in[3], double out[3]) {
                     for (int i = 0; i < 3; ++i)
                         out[i] = ref::srgb_encode(in[i]);
                 },
                 true, true});
}

} // namespace ag::bench
