// The one part of the GL test host that differs between window systems: how the GL 4.5 core
// context is created, made current and loaded. gl_host.cpp owns everything GL-side (targets,
// clears, depth writes, read-back, the KHR_debug callback) and runs it on any of these.
#pragma once

#include <opal/opal_gl.h>

#include <memory>
#include <string>

namespace opal::hosts {

class GlContext {
public:
    virtual ~GlContext() = default;
    // Loader for this context (the host's own calls and Opal's backend desc).
    virtual opal_gl_get_proc_address loader() const = 0;
    virtual void* loader_user_data() const = 0;
    // How the context was made, for Host::description(): "OSMesa", "EGL device 0 (...)".
    virtual std::string origin() const = 0;
};

// OSMesa (llvmpipe). nullptr with *error set when no GL 4.5 core context can be made.
std::unique_ptr<GlContext> create_osmesa_context(std::string* error);

// EGL without a window system, current with no surface (EGL_KHR_surfaceless_context).
// hardware_only: only EGL_EXT_platform_device devices that are not software renderers; else
// hardware devices first, then the software device and the surfaceless Mesa platform.
// nullptr with *error set (every attempt's reason) when none gives a GL 4.5 core context.
std::unique_ptr<GlContext> create_egl_context(bool hardware_only, std::string* error);

}  // namespace opal::hosts
