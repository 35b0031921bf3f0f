// Rows of the ocio node: OCIO's GPU shader against the baked LUT at three lattice sizes, on
// the test config's sRGB/Film view with its warm look (a log curve, a CDL, a 9^3 film LUT,
// a 1D display curve: tests/data/ocio/config.ocio), and a matrix-only conversion. The
// truth is OpenColorIO's own CPU processor on each sanitised pixel. Without OpenColorIO in
// the build there are no rows.
#include "rows.h"

#if AG_HAVE_OCIO
#include <OpenColorIO/OpenColorIO.h>

#include <algorithm>
#include <memory>
#endif

namespace ag::bench {

#if AG_HAVE_OCIO
namespace {

namespace OCIO = OCIO_NAMESPACE;

// The processor's CPU side applied to one pixel, sanitised as the node does.
Reference cpu_reference(const OCIO::ConstProcessorRcPtr& proc) {
    std::shared_ptr<const OCIO::CPUProcessor> cpu = proc->getDefaultCPUProcessor();
    return [cpu](const double in[3], double out[3]) {
        float p[3] = {float(in[0]), float(in[1]), float(in[2])};
        cpu->applyRGB(p);
        for (int c = 0; c < 3; ++c)
            out[c] = std::isnan(p[c]) ? 0.0 : std::clamp(double(p[c]), -65504.0, 65504.0);
    };
}

} // namespace

void ocio_rows(std::vector<Row>& r, const Settings&) {
    // Relative: a graph's paths stay inside its folder, and a row's graph is read from the
    // working directory, the checkout's root (as `make bench` runs it, like the cache dir).
    const std::string config = "tests/data/ocio/config.ocio";
    const OCIO::ConstConfigRcPtr cfg = OCIO::Config::CreateFromFile(config.c_str());
    OCIO::DisplayViewTransformRcPtr dv = OCIO::DisplayViewTransform::Create();
    dv->setSrc("linear");
    dv->setDisplay("sRGB");
    dv->setView("Film");
    OCIO::LegacyViewingPipelineRcPtr vp = OCIO::LegacyViewingPipeline::Create();
    vp->setDisplayViewTransform(dv);
    vp->setLooksOverrideEnabled(true);
    vp->setLooksOverride("warm");
    const Reference film = cpu_reference(vp->getProcessor(cfg, cfg->getCurrentContext()));
    const std::string head = R"({"id":"fx","type":"ocio","inputs":{"color":"scene.color"},)"
                             R"("params":{"config":")" +
                             config + R"(",)";
    const std::string view = R"("display":"sRGB","view":"Film","look":"warm")";
    Row shader{"ocio", "shader, sRGB/Film + warm", head + view + "}}", film, true, true};
    shader.group = "ocio: sRGB/Film + warm";
    r.push_back(shader);
    for (int n : {17, 33, 65}) {
        Row baked{"ocio",
                  "baked " + std::to_string(n) + "^3, sRGB/Film + warm",
                  head + view + R"(,"method":"baked","lattice":)" + std::to_string(n) + "}}",
                  film,
                  true,
                  false};
        baked.group = shader.group;
        r.push_back(baked);
    }
    // Where the shader path's time goes: the same view without the look's CDL (three
    // pows), and a view of a matrix, a clamp and the 1D LUT only (no log, no 3D LUT).
    for (const char* v : {"Film", "Standard"}) {
        OCIO::DisplayViewTransformRcPtr t = OCIO::DisplayViewTransform::Create();
        t->setSrc("linear");
        t->setDisplay("sRGB");
        t->setView(v);
        Row row{"ocio",
                std::string("shader, sRGB/") + v + ", no look",
                head + R"("display":"sRGB","view":")" + v + R"("}})",
                cpu_reference(cfg->getProcessor(t)),
                true,
                false};
        row.group = std::string("ocio: sRGB/") + v;
        r.push_back(row);
    }
    Row matrix{"ocio",
               "shader, linear to rec709_linear (a matrix)",
               head + R"("src":"linear","dst":"rec709_linear"}})",
               cpu_reference(cfg->getProcessor("linear", "rec709_linear")),
               false,
               false};
    matrix.group = "ocio: matrix";
    r.push_back(matrix);
}
#else
void ocio_rows(std::vector<Row>&, const Settings&) {}
#endif

} // namespace ag::bench
