/*
 * bridge.cpp - OpenColorIO and OpenImageIO behind extern "C" (see bridge.h).
 *
 * Kept thin on purpose: name checks, one display pipeline, one image writer and text drawing.
 * Every entry point catches every exception, since none may cross into C.
 */
#include "tonemap/bridge.h"
#include "tonemap/display_tag.h"

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <stdexcept>
#include <string>
#include <strings.h>
#include <vector>

extern "C" {
#include "io/escape.h"
#include "io/memory.h"
}

namespace OCIO = OCIO_NAMESPACE;

namespace {

// Every message leaves the bridge escaped: it quotes names from the OCIO config and texts of
// the libraries (which may quote a file), any of which could hold terminal control sequences.
void set_err(char *err, size_t errlen, const std::string &msg)
{
    if (!err || !errlen)
        return;
    std::string one = msg;
    for (char &c : one)
        if (c == '\n' || c == '\r')
            c = ' ';
    umb_escape(err, errlen, one.data(), one.size());
}

std::string size_text(uint64_t bytes)
{
    char buf[64];
    return umb_memory_format(bytes, buf, sizeof buf);
}

// "out of memory" naming what was being done, its subject and how large it was.
std::string oom(const char *subject, const char *what, size_t npixels, size_t bytes)
{
    return std::string(subject && subject[0] ? subject : "(image)") + ": out of memory " + what +
           " (" + std::to_string(npixels) + " pixels, " + size_text(bytes) + ")";
}

bool same_name(const char *a, const char *b)
{
    // OCIO compares display, view and look names without regard to case.
    return strcasecmp(a, b) == 0;
}

std::string quoted_list(const std::string &items)
{
    return items.empty() ? std::string("none") : items;
}

void append_name(std::string &list, const char *name)
{
    if (!list.empty())
        list += ", ";
    list += '"';
    list += name;
    list += '"';
}

// Resolves the request's names against the config; throws std::runtime_error with the message.
struct Resolved {
    OCIO::ConstConfigRcPtr config;
    std::string display, view, look;
};

Resolved resolve(const umb_ocio_request *rq, umb_ocio_result *res)
{
    Resolved r;
    const std::string cfg = rq->config ? rq->config : "";
    try {
        r.config = OCIO::Config::CreateFromFile(cfg.c_str());
    } catch (const std::exception &e) {
        throw std::runtime_error(cfg + ": cannot load the OCIO config: " + e.what());
    }

    if (!rq->from || !r.config->getColorSpace(rq->from)) {
        std::string known;
        for (int i = 0; i < r.config->getNumColorSpaces(); i++)
            append_name(known, r.config->getColorSpaceNameByIndex(i));
        throw std::runtime_error(cfg + ": no colour space \"" + (rq->from ? rq->from : "") +
                                 "\" (it has " + quoted_list(known) + ")");
    }

    std::string known;
    for (int i = 0; i < r.config->getNumDisplays(); i++) {
        const char *d = r.config->getDisplay(i);
        append_name(known, d);
        if (rq->display && same_name(d, rq->display))
            r.display = d;
    }
    if (r.display.empty())
        throw std::runtime_error(cfg + ": no display \"" + (rq->display ? rq->display : "") +
                                 "\" (displays: " + quoted_list(known) + ")");

    known.clear();
    for (int i = 0; i < r.config->getNumViews(r.display.c_str()); i++) {
        const char *v = r.config->getView(r.display.c_str(), i);
        append_name(known, v);
        if (rq->view && same_name(v, rq->view))
            r.view = v;
    }
    if (r.view.empty())
        throw std::runtime_error(cfg + ": display \"" + r.display + "\" has no view \"" +
                                 (rq->view ? rq->view : "") + "\" (views: " +
                                 quoted_list(known) + ")");

    if (rq->look && rq->look[0]) {
        known.clear();
        for (int i = 0; i < r.config->getNumLooks(); i++) {
            const char *l = r.config->getLookNameByIndex(i);
            append_name(known, l);
            if (same_name(l, rq->look))
                r.look = l;
        }
        if (r.look.empty())
            throw std::runtime_error(cfg + ": no look \"" + rq->look + "\" (looks: " +
                                     quoted_list(known) + ")");
    }

    // A shared view names its display colour space as <USE_DISPLAY_NAME>.
    std::string cs = r.config->getDisplayViewColorSpaceName(r.display.c_str(), r.view.c_str());
    if (cs == OCIO::OCIO_VIEW_USE_DISPLAY_NAME)
        cs = r.display;
    OCIO::ConstColorSpaceRcPtr space = r.config->getColorSpace(cs.c_str());
    if (res) {
        std::memset(res, 0, sizeof *res);
        std::snprintf(res->colorspace, sizeof res->colorspace, "%s",
                      space ? space->getName() : cs.c_str());
        res->hdr = space && std::strcmp(space->getEncoding(), "hdr-video") == 0;
        res->data = space && space->isData();
    }
    return r;
}

}  // namespace

extern "C" int umb_ocio_check(const umb_ocio_request *rq, umb_ocio_result *res, char *err,
                              size_t errlen)
{
    try {
        resolve(rq, res);
        return 0;
    } catch (const std::exception &e) {
        set_err(err, errlen, e.what());
    } catch (...) {
        set_err(err, errlen, "OpenColorIO: unknown error");
    }
    return -1;
}

extern "C" int umb_ocio_apply(const umb_ocio_request *rq, float *px, size_t npixels, int stride,
                              umb_ocio_result *res, char *err, size_t errlen)
{
    try {
        if (stride != 3 && stride != 4)
            throw std::runtime_error("umb_ocio_apply: stride must be 3 or 4");
        Resolved r = resolve(rq, res);

        OCIO::DisplayViewTransformRcPtr dvt = OCIO::DisplayViewTransform::Create();
        dvt->setSrc(rq->from);
        dvt->setDisplay(r.display.c_str());
        dvt->setView(r.view.c_str());
        // LegacyViewingPipeline is OCIO's own viewer pipeline: its linear CC sits in the
        // scene_linear role, so exposure is a scene-referred grade whatever the source space.
        OCIO::LegacyViewingPipelineRcPtr vp = OCIO::LegacyViewingPipeline::Create();
        vp->setDisplayViewTransform(dvt);
        if (rq->exposure != 0.0) {
            const double k = std::exp2(rq->exposure);
            const double m44[16] = {k, 0, 0, 0, 0, k, 0, 0, 0, 0, k, 0, 0, 0, 0, 1};
            OCIO::MatrixTransformRcPtr mt = OCIO::MatrixTransform::Create();
            mt->setMatrix(m44);
            vp->setLinearCC(mt);
        }
        if (!r.look.empty()) {
            vp->setLooksOverrideEnabled(true);
            vp->setLooksOverride(r.look.c_str());
        }
        OCIO::ConstProcessorRcPtr proc = vp->getProcessor(r.config);
        // The default CPU processor is the one oiiotool uses: the two paths agree bit for bit.
        OCIO::ConstCPUProcessorRcPtr cpu = proc->getDefaultCPUProcessor();
        // In slices: OCIO's scratch is about 60 bytes per pixel of the row it is given, so
        // one row of the whole image would cost several times the image itself.
        const ptrdiff_t cs = sizeof(float), xs = cs * stride;
        const size_t slice = 65536;
        for (size_t at = 0; at < npixels; at += slice) {
            const size_t n = npixels - at < slice ? npixels - at : slice;
            OCIO::PackedImageDesc desc(px + at * (size_t)stride, (long)n, 1,
                                       stride == 4 ? OCIO::CHANNEL_ORDERING_RGBA
                                                   : OCIO::CHANNEL_ORDERING_RGB,
                                       OCIO::BIT_DEPTH_F32, cs, xs, xs * (ptrdiff_t)n);
            cpu->apply(desc);
        }
        return 0;
    } catch (const std::bad_alloc &) {
        set_err(err, errlen, oom(rq->subject, "applying the colour transform", npixels,
                                 npixels * (size_t)stride * sizeof(float)));
    } catch (const std::exception &e) {
        set_err(err, errlen, e.what());
    } catch (...) {
        set_err(err, errlen, "OpenColorIO: unknown error");
    }
    return -1;
}

namespace {

// OIIO keeps error text per thread; fetching it also keeps it from being printed at exit.
std::string oiio_error(const std::string &fallback)
{
    std::string e = OIIO::geterror();
    return e.empty() ? fallback : e;
}

}  // namespace

extern "C" int umb_oiio_can_write(const char *path)
{
    try {
        auto out = OIIO::ImageOutput::create(path);
        OIIO::geterror();
        return out ? 1 : 0;
    } catch (...) {
        return 0;
    }
}

struct umb_encoded {
    std::vector<unsigned char> bytes;
};

extern "C" size_t umb_oiio_encoded_bound(int width, int height, int nch, umb_depth depth)
{
    const size_t sample = depth == UMB_DEPTH_UINT8 ? 1 : 2;
    size_t raw, rows, out;
    // Uncompressible pixels grow a little under zlib and JPEG: 1/64 more, a few bytes per row,
    // and room for headers, metadata and offset tables.
    if (width <= 0 || height <= 0 || nch <= 0 ||
        umb_size_mul((size_t)width * (size_t)nch, (size_t)height, &raw) ||
        umb_size_mul(raw, sample, &raw) || umb_size_mul((size_t)height, 16, &rows) ||
        __builtin_add_overflow(raw, raw / 64, &out) || __builtin_add_overflow(out, rows, &out) ||
        __builtin_add_overflow(out, (size_t)1 << 20, &out))
        return SIZE_MAX;
    return out;
}

extern "C" const unsigned char *umb_encoded_data(const umb_encoded *e)
{
    return e ? e->bytes.data() : nullptr;
}

extern "C" size_t umb_encoded_size(const umb_encoded *e)
{
    return e ? e->bytes.size() : 0;
}

extern "C" void umb_encoded_free(umb_encoded *e)
{
    delete e;
}

namespace {

// OpenImageIO 2.4 writes a PNG colour chunk only for its own names ("sRGB", "GammaCorrectedN"),
// never cHRM: the chunks of the display go in right after IHDR, where the PNG specification
// wants them (before PLTE and IDAT).
void png_insert_colour(std::vector<unsigned char> &png, const umb_display_tag *tag,
                       const char *path)
{
    unsigned char chunks[128];
    const size_t n = umb_display_png_chunks(tag, chunks, sizeof chunks);
    const size_t ihdr_end = 8 + 8 + 13 + 4;  // signature, IHDR's length+type, data, CRC
    if (n == 0)
        return;
    if (png.size() < ihdr_end || std::memcmp(png.data() + 12, "IHDR", 4) != 0)
        throw std::runtime_error(std::string(path) + ": the PNG encoder wrote no IHDR first");
    png.insert(png.begin() + (std::ptrdiff_t)ihdr_end, chunks, chunks + n);
}

}  // namespace

extern "C" int umb_oiio_encode(const char *format_path, const float *px, int width, int height,
                               int nch, umb_depth depth, const char *colorspace,
                               const umb_meta *meta, int nmeta, umb_encoded **result, char *err,
                               size_t errlen)
{
    *result = nullptr;
    umb_encoded *enc = nullptr;
    const size_t npixels = (size_t)(width > 0 ? width : 0) * (size_t)(height > 0 ? height : 0);
    const size_t bound = umb_oiio_encoded_bound(width, height, nch, depth);
    try {
        enc = new umb_encoded;
        if (bound == SIZE_MAX)
            throw std::bad_alloc();
        enc->bytes.reserve(bound);  // one allocation: growth would briefly hold two copies
        // Declared before the writer, so that it outlives the writer's own close on unwinding.
        OIIO::Filesystem::IOVecOutput proxy(enc->bytes);
        auto out = OIIO::ImageOutput::create(format_path);
        if (!out)
            throw std::runtime_error(std::string(format_path) + ": " +
                                     oiio_error("no image writer for this file name"));
        // The encoder writes into memory only: no file of the library's is ever opened, so a
        // full disk or a signal can only meet the caller's own checked writes.
        if (!out->supports("ioproxy"))
            throw std::runtime_error(std::string(format_path) + ": the " + out->format_name() +
                                     " writer cannot encode into memory");
        if (!out->set_ioproxy(&proxy))
            throw std::runtime_error(std::string(format_path) + ": cannot encode: " +
                                     out->geterror());
        OIIO::TypeDesc type = depth == UMB_DEPTH_UINT8    ? OIIO::TypeDesc::UINT8
                              : depth == UMB_DEPTH_UINT16 ? OIIO::TypeDesc::UINT16
                                                          : OIIO::TypeDesc::HALF;
        OIIO::ImageSpec spec(width, height, nch, type);
        if (colorspace && colorspace[0]) {
            spec.attribute("oiio:ColorSpace", colorspace);
            // OIIO keeps oiio:* out of TIFF and EXR headers; this copy survives in EXR and PNG.
            spec.attribute("umbra:colorSpace", colorspace);
        }
        for (int i = 0; i < nmeta; i++)
            spec.attribute(meta[i].name, meta[i].value);
        const std::string fmt = out->format_name();
        if (fmt == "jpeg") {
            spec.attribute("Compression", "jpeg:95");
            spec.attribute("jpeg:subsampling", "4:4:4");  // false colour has sharp hue edges
        }
        else if (fmt == "tiff" || fmt == "openexr")
            spec.attribute("compression", "zip");
        const umb_display_tag *tag = umb_display_tag_find(colorspace);
        // EXR readers take pixels as linear light in the header's primaries: naming the display
        // primaries at least keeps a reader from assuming ACES or Rec.709; umbra:colorSpace
        // names the encoding (PQ code values, not light).
        if (tag && fmt == "openexr")
            spec.attribute("chromaticities", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 8), tag->xy);
        if (!out->open(format_path, spec))
            throw std::runtime_error(std::string(format_path) + ": cannot encode: " +
                                     out->geterror());
        bool ok = out->write_image(OIIO::TypeDesc::FLOAT, px);
        std::string why = ok ? "" : out->geterror();
        if (!out->close() && ok) {
            ok = false;
            why = out->geterror();
        }
        out->geterror();  // a warning left on success (TIFF's Exif directory) is not an error
        if (!ok)
            throw std::runtime_error(std::string(format_path) + ": cannot encode: " + why);
        if (tag && fmt == "png")
            png_insert_colour(enc->bytes, tag, format_path);
        *result = enc;
        OIIO::geterror();
        return 0;
    } catch (const std::bad_alloc &) {
        set_err(err, errlen, oom(format_path, "encoding the picture", npixels, bound));
    } catch (const std::exception &e) {
        set_err(err, errlen, e.what());
    } catch (...) {
        set_err(err, errlen, std::string(format_path ? format_path : "") + ": unknown error");
    }
    delete enc;
    OIIO::geterror();
    return -1;
}

extern "C" int umb_oiio_text(float *px, int width, int height, int x, int y, int size,
                             const char *font, const char *text, const float rgb[3], char *err,
                             size_t errlen)
{
    try {
        OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::FLOAT);
        OIIO::ImageBuf buf(spec, px);  // wraps the caller's pixels, no copy
        if (!OIIO::ImageBufAlgo::render_text(buf, x, y, text, size, font,
                                             OIIO::cspan<float>(rgb, 3)))
            throw std::runtime_error(std::string("cannot draw text in font \"") + font + "\": " +
                                     (buf.has_error() ? buf.geterror() : oiio_error("")));
        return 0;
    } catch (const std::exception &e) {
        set_err(err, errlen, e.what());
    } catch (...) {
        set_err(err, errlen, "OpenImageIO: unknown error drawing text");
    }
    OIIO::geterror();
    return -1;
}

extern "C" int umb_oiio_text_size(const char *text, int size, const char *font, int *width,
                                  int *ascent, char *err, size_t errlen)
{
    try {
        OIIO::ROI r = OIIO::ImageBufAlgo::text_size(text, size, font);
        if (!r.defined())
            throw std::runtime_error(std::string("cannot use font \"") + font +
                                     "\": " + oiio_error("not found"));
        *width = r.xend - r.xbegin;
        *ascent = -r.ybegin;
        return 0;
    } catch (const std::exception &e) {
        set_err(err, errlen, e.what());
    } catch (...) {
        set_err(err, errlen, "OpenImageIO: unknown error measuring text");
    }
    OIIO::geterror();
    return -1;
}
