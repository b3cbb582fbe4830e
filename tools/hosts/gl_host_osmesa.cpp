// The OSMesa context of the GL test host: Mesa's off-screen GL (llvmpipe), on every machine.
#include "hosts/gl_host_context.h"

// glcorearb.h first: it declares the PFN types of every core function; osmesa.h then adds the
// OSMesa entry points (its GL/gl.h include repeats compatible declarations).
#include <GL/glcorearb.h>
#include <GL/osmesa.h>

namespace opal::hosts {
namespace {

void* osmesa_get_proc_address(const char* name, void*) { return reinterpret_cast<void*>(OSMesaGetProcAddress(name)); }

class OsmesaContext final : public GlContext {
public:
    ~OsmesaContext() override {
        if (context_) OSMesaDestroyContext(context_);
    }

    bool create(std::string* error) {
        // osmesa.h (Mesa 22) has no context-flags attribute, so a KHR_debug "debug context" cannot
        // be requested; Mesa still delivers debug output once GL_DEBUG_OUTPUT is enabled.
        const int attributes[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                                  OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 4,
                                  OSMESA_CONTEXT_MINOR_VERSION, 5, 0};
        context_ = OSMesaCreateContextAttribs(attributes, nullptr);
        if (!context_) {
            *error = "OSMesaCreateContextAttribs could not create a GL 4.5 core context";
            return false;
        }
        if (!OSMesaMakeCurrent(context_, default_framebuffer_, GL_UNSIGNED_BYTE, 16, 16)) {
            *error = "OSMesaMakeCurrent failed";
            return false;
        }
        return true;
    }

    opal_gl_get_proc_address loader() const override { return osmesa_get_proc_address; }
    void* loader_user_data() const override { return nullptr; }
    std::string origin() const override { return "OSMesa"; }

private:
    OSMesaContext context_ = nullptr;
    unsigned char default_framebuffer_[16 * 16 * 4] = {};  // OSMesa needs one; Opal and the tests use textures
};

}  // namespace

std::unique_ptr<GlContext> create_osmesa_context(std::string* error) {
    auto context = std::make_unique<OsmesaContext>();
    if (!context->create(error)) return nullptr;
    return context;
}

}  // namespace opal::hosts
