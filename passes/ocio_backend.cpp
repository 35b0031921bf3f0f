// The ocio node's OpenColorIO side (passes/ocio_backend.h): the config read with a size
// cap, the user's names checked against it, the processor built, and then OCIO's GPU
// shader (passes/ocio_shader.cpp) or, where that does not apply or is not asked for, the
// CPU processor evaluated on a 3D lattice behind a log2 shaper (the baked path).
#include "passes/ocio_backend.h"

#include "engine/base/echo.h"
#include "engine/base/error.h"
#include "engine/io/read_capped.h"
#include "passes/ocio_shader.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <sstream>

namespace ag::nodes {

namespace OCIO = OCIO_NAMESPACE;

// OCIO reports a bad file as OCIO::Exception, but its readers may also throw what the
// standard library does (std::bad_alloc): every try below holds OCIO calls only, so it
// catches std::exception and never one of afterglow's own errors.

namespace {

// Studio configs are text of a few hundred KiB (ACES 1.3's is under 1 MiB); the cap only
// keeps a wrong file (a device, a huge binary) from being read whole.
constexpr size_t kMaxOcioConfigBytes = size_t(16) << 20;

std::string quoted(const std::string& s) {
    return "'" + config::echo(s) + "'";
}

// "a, b, c": what the config offers, cut to a readable length.
std::string listing(const std::vector<std::string>& names) {
    std::string out;
    for (const std::string& n : names)
        out += (out.empty() ? "" : ", ") + config::echo(n, 60);
    return config::echo(out, 400);
}

struct Context {
    const OcioRequest& req;
    std::string file;
    [[noreturn]] void name_error(const std::string& param, const std::string& what,
                                 const std::string& name, const std::vector<std::string>& has,
                                 const std::string& of = "") const {
        fail_config("pass '" + req.pass + "', params." + param + ": " + what + " " + quoted(name) +
                    of + " is not in " + config::echo(file) + " (it has: " + listing(has) + ")");
    }
    [[noreturn]] void file_error(const std::string& what) const {
        fail_input("pass '" + req.pass + "', config " + config::echo(file) + ": " +
                   config::printable_message(what));
    }
};

OCIO::ConstConfigRcPtr load(const Context& c) {
    std::string text;
    try {
        text = read_file_capped(c.file, kMaxOcioConfigBytes, "OpenColorIO config",
                                ErrorKind::InputData);
    } catch (const Error& e) {
        fail_input("pass '" + c.req.pass + "', params.config: " + e.what());
    }
    try {
        std::istringstream in(text);
        OCIO::ConfigRcPtr cfg = OCIO::Config::CreateFromStream(in)->createEditableCopy();
        // Search paths resolve against the config's folder, as OCIO does for its own loads.
        cfg->setWorkingDir(std::filesystem::path(c.file).parent_path().string().c_str());
        cfg->validate();
        return cfg;
    } catch (const std::exception& e) {
        c.file_error(e.what());
    }
}

void check_space(const Context& c, const OCIO::ConstConfigRcPtr& cfg, const std::string& param,
                 const std::string& name) {
    if (cfg->getColorSpace(name.c_str())) return;
    std::vector<std::string> has;
    for (int i = 0; i < cfg->getNumColorSpaces(); ++i)
        has.push_back(cfg->getColorSpaceNameByIndex(i));
    c.name_error(param, "colour space", name, has);
}

// The looks a look string names ("a", "+a, -b", "a | b": OCIO's syntax), each checked.
void check_looks(const Context& c, const OCIO::ConstConfigRcPtr& cfg, const std::string& looks) {
    std::string word;
    const auto flush = [&] {
        const size_t b = word.find_first_not_of(" \t+-"), e = word.find_last_not_of(" \t");
        const std::string name = b == std::string::npos ? "" : word.substr(b, e - b + 1);
        word.clear();
        if (name.empty() || cfg->getLook(name.c_str())) return;
        std::vector<std::string> has;
        for (int i = 0; i < cfg->getNumLooks(); ++i)
            has.push_back(cfg->getLookNameByIndex(i));
        c.name_error("look", "look", name, has);
    };
    for (char ch : looks) {
        if (ch == ',' || ch == '|')
            flush();
        else
            word += ch;
    }
    flush();
}

OCIO::ConstProcessorRcPtr processor(const Context& c, const OCIO::ConstConfigRcPtr& cfg) {
    const OcioRequest& r = c.req;
    const std::string src = r.src.empty() ? std::string(OCIO::ROLE_SCENE_LINEAR) : r.src;
    check_space(c, cfg, r.src.empty() ? "src (default: the scene_linear role)" : "src", src);
    if (!r.looks.empty()) check_looks(c, cfg, r.looks);
    OCIO::ConstTransformRcPtr t;
    if (!r.dst.empty()) {
        check_space(c, cfg, "dst", r.dst);
        if (r.looks.empty()) {
            OCIO::ColorSpaceTransformRcPtr cs = OCIO::ColorSpaceTransform::Create();
            cs->setSrc(src.c_str());
            cs->setDst(r.dst.c_str());
            t = cs;
        } else {
            OCIO::LookTransformRcPtr lt = OCIO::LookTransform::Create();
            lt->setSrc(src.c_str());
            lt->setDst(r.dst.c_str());
            lt->setLooks(r.looks.c_str());
            t = lt;
        }
    } else {
        std::vector<std::string> has;
        for (int i = 0; i < cfg->getNumDisplays(); ++i)
            has.push_back(cfg->getDisplay(i));
        if (std::find(has.begin(), has.end(), r.display) == has.end())
            c.name_error("display", "display", r.display, has);
        std::string view = r.view.empty() ? cfg->getDefaultView(r.display.c_str()) : r.view;
        has.clear();
        for (int i = 0; i < cfg->getNumViews(r.display.c_str()); ++i)
            has.push_back(cfg->getView(r.display.c_str(), i));
        if (std::find(has.begin(), has.end(), view) == has.end())
            c.name_error("view", "view", view, has, " of display " + quoted(r.display));
        OCIO::DisplayViewTransformRcPtr dv = OCIO::DisplayViewTransform::Create();
        dv->setSrc(src.c_str());
        dv->setDisplay(r.display.c_str());
        dv->setView(view.c_str());
        if (!r.looks.empty()) {
            // A look on top of the view's own: OCIO's viewing pipeline applies it in its
            // process space before the view, as the applications' look menus do.
            OCIO::LegacyViewingPipelineRcPtr vp = OCIO::LegacyViewingPipeline::Create();
            vp->setDisplayViewTransform(dv);
            vp->setLooksOverrideEnabled(true);
            vp->setLooksOverride(r.looks.c_str());
            try {
                return vp->getProcessor(cfg, cfg->getCurrentContext());
            } catch (const std::exception& e) {
                c.file_error(e.what());
            }
        }
        t = dv;
    }
    try {
        return cfg->getProcessor(t);
    } catch (const std::exception& e) {
        c.file_error(e.what()); // a LUT file missing or corrupt, a transform it cannot build
    }
}

// Lattice point k of n (shaders/ocio_baked.comp inverts this): 0 is black exactly, 1..n-1
// are log2-spaced from 0.18 * 2^min_ev to 0.18 * 2^max_ev.
double shaper_decode(int k, int n, double min_ev, double max_ev) {
    if (k == 0) return 0.0;
    return 0.18 * std::exp2(min_ev + (max_ev - min_ev) * double(k - 1) / double(n - 2));
}

OcioBaked bake(const OcioRequest& r, const OCIO::ConstProcessorRcPtr& proc) {
    const int n = r.lattice;
    std::vector<float> axis(static_cast<size_t>(n));
    for (int k = 0; k < n; ++k)
        axis[size_t(k)] = float(shaper_decode(k, n, r.shaper_min_ev, r.shaper_max_ev));
    OcioBaked b;
    b.lattice = n;
    b.rgb.resize(size_t(n) * n * n * 3);
    for (size_t i = 0, e = size_t(n) * n * n; i < e; ++i) {
        b.rgb[3 * i] = axis[i % size_t(n)];
        b.rgb[3 * i + 1] = axis[i / size_t(n) % size_t(n)];
        b.rgb[3 * i + 2] = axis[i / (size_t(n) * n)];
    }
    OCIO::PackedImageDesc img(b.rgb.data(), long(n) * n, n, 3);
    proc->getDefaultCPUProcessor()->apply(img);
    for (float& v : b.rgb) // what the shader path's output sanitising does, once here
        v = std::isnan(v) ? 0.0f : std::clamp(v, -65504.0f, 65504.0f);
    return b;
}

} // namespace

OcioProgram ocio_program(const OcioRequest& r) {
    std::string file = r.config_path;
    if (file.empty()) {
        const char* env = std::getenv("OCIO");
        if (!env || !*env)
            fail_config("pass '" + r.pass + "', params.config: empty, and $OCIO is not set");
        file = env;
    }
    const Context c{r, file};
    const OCIO::ConstConfigRcPtr cfg = load(c);
    const OCIO::ConstProcessorRcPtr proc = processor(c, cfg);
    OcioProgram p;
    p.config_file = file;
    if (!r.baked) {
        try {
            OcioShaderResult s = ocio_shader(proc->getDefaultGPUProcessor());
            p.shader = std::move(s.shader);
            p.why_baked = std::move(s.why_not);
        } catch (const std::exception& e) {
            p.why_baked = std::string("OCIO has no GPU shader for it: ") + e.what();
        }
        if (!p.shader.glsl.empty()) return p;
    }
    try {
        p.baked = bake(r, proc);
    } catch (const std::exception& e) {
        c.file_error(e.what());
    }
    return p;
}

std::string ocio_version() {
    return OCIO::GetVersion();
}

} // namespace ag::nodes
