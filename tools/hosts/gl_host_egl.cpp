// The EGL context of the GL test host: no window system, no surface. A GPU is found through
// EGL_EXT_platform_device (a device without EGL_MESA_device_software is hardware); Mesa's
// software device and its surfaceless platform serve when EGL is forced on a machine without one.
#include "hosts/gl_host_context.h"

#define EGL_NO_X11  // eglplatform.h would otherwise pull in Xlib (and its None/Bool macros)
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <vector>

namespace opal::hosts {
namespace {

void* egl_get_proc_address(const char* name, void*) { return reinterpret_cast<void*>(eglGetProcAddress(name)); }

// Whole-token match in a space-separated extension string.
bool has_extension(const char* list, const char* name) {
    if (!list) return false;
    const size_t length = std::strlen(name);
    for (const char* at = list; (at = std::strstr(at, name)) != nullptr; at += length) {
        const bool starts = at == list || at[-1] == ' ';
        const bool ends = at[length] == '\0' || at[length] == ' ';
        if (starts && ends) return true;
    }
    return false;
}

std::string egl_error_text(const char* call) {
    char text[96];
    std::snprintf(text, sizeof(text), "%s failed (EGL error 0x%04X)", call, static_cast<unsigned>(eglGetError()));
    return text;
}

// eglGetPlatformDisplay gives every caller the same EGLDisplay for the same device, and
// eglTerminate ends it for all of them, so hosts count their uses and the last one terminates.
std::mutex g_display_mutex;
std::map<EGLDisplay, int> g_display_users;

void acquire_display(EGLDisplay display) {
    std::lock_guard<std::mutex> lock(g_display_mutex);
    ++g_display_users[display];
}

void release_display(EGLDisplay display) {
    std::lock_guard<std::mutex> lock(g_display_mutex);
    auto found = g_display_users.find(display);
    if (found == g_display_users.end() || --found->second > 0) return;
    g_display_users.erase(found);
    eglTerminate(display);
}

// One way of getting a display: a device of EGL_EXT_platform_device or the surfaceless platform.
struct Candidate {
    EGLenum platform;
    void* native;
    std::string origin;
};

class EglContext final : public GlContext {
public:
    ~EglContext() override {
        if (context_ != EGL_NO_CONTEXT) {
            if (eglGetCurrentContext() == context_) eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
            eglDestroyContext(display_, context_);
        }
        if (display_ != EGL_NO_DISPLAY) release_display(display_);
    }

    bool create(PFNEGLGETPLATFORMDISPLAYEXTPROC get_platform_display, const Candidate& candidate, std::string* error) {
        display_ = get_platform_display(candidate.platform, candidate.native, nullptr);
        if (display_ == EGL_NO_DISPLAY) return fail(error, egl_error_text("eglGetPlatformDisplayEXT"));
        EGLint major = 0, minor = 0;
        if (!eglInitialize(display_, &major, &minor)) {
            display_ = EGL_NO_DISPLAY;
            return fail(error, egl_error_text("eglInitialize"));
        }
        acquire_display(display_);
        const char* extensions = eglQueryString(display_, EGL_EXTENSIONS);
        const bool egl15 = major > 1 || (major == 1 && minor >= 5);
        const bool khr_create_context = has_extension(extensions, "EGL_KHR_create_context");
        if (!khr_create_context && !egl15) return fail(error, "no EGL_KHR_create_context (needed for a core profile)");
        if (!has_extension(extensions, "EGL_KHR_surfaceless_context")) return fail(error, "no EGL_KHR_surfaceless_context");
        if (!eglBindAPI(EGL_OPENGL_API)) return fail(error, egl_error_text("eglBindAPI(EGL_OPENGL_API)"));

        EGLConfig config = EGL_NO_CONFIG_KHR;
        if (!has_extension(extensions, "EGL_KHR_no_config_context")) {
            // Surface type 0: any config; the context never gets a surface.
            const EGLint wanted[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, 0, EGL_NONE};
            EGLint count = 0;
            if (!eglChooseConfig(display_, wanted, &config, 1, &count) || count < 1)
                return fail(error, "no EGL config renders OpenGL");
        }
        // A debug context where the driver accepts one (KHR_debug output is checked either way).
        const EGLint debug_flag[] = {khr_create_context ? EGLint(EGL_CONTEXT_FLAGS_KHR) : EGLint(EGL_CONTEXT_OPENGL_DEBUG),
                                     khr_create_context ? EGLint(EGL_CONTEXT_OPENGL_DEBUG_BIT_KHR) : EGLint(EGL_TRUE)};
        for (bool debug : {true, false}) {
            std::vector<EGLint> attributes = {EGL_CONTEXT_MAJOR_VERSION_KHR, 4, EGL_CONTEXT_MINOR_VERSION_KHR, 5,
                                              EGL_CONTEXT_OPENGL_PROFILE_MASK_KHR, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT_KHR};
            if (debug) attributes.insert(attributes.end(), debug_flag, debug_flag + 2);
            attributes.push_back(EGL_NONE);
            context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, attributes.data());
            if (context_ != EGL_NO_CONTEXT) {
                debug_ = debug;
                break;
            }
        }
        if (context_ == EGL_NO_CONTEXT) return fail(error, egl_error_text("eglCreateContext (GL 4.5 core)"));
        if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
            return fail(error, egl_error_text("eglMakeCurrent (surfaceless)"));
        const char* vendor = eglQueryString(display_, EGL_VENDOR);
        origin_ = candidate.origin + ", EGL " + std::to_string(major) + "." + std::to_string(minor) + " " +
                  (vendor ? vendor : "(no vendor)") + (debug_ ? ", debug context" : "");
        return true;
    }

    opal_gl_get_proc_address loader() const override { return egl_get_proc_address; }
    void* loader_user_data() const override { return nullptr; }
    std::string origin() const override { return origin_; }

private:
    static bool fail(std::string* error, const std::string& why) {
        *error = why;
        return false;
    }

    EGLDisplay display_ = EGL_NO_DISPLAY;
    EGLContext context_ = EGL_NO_CONTEXT;
    bool debug_ = false;
    std::string origin_;
};

}  // namespace

std::unique_ptr<GlContext> create_egl_context(bool hardware_only, std::string* error) {
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);  // NULL without EGL_EXT_client_extensions
    auto get_platform_display =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!client || !get_platform_display || !has_extension(client, "EGL_EXT_platform_base")) {
        *error = "EGL has no client extensions or no EGL_EXT_platform_base";
        return nullptr;
    }

    std::vector<Candidate> hardware, software;
    auto query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    auto query_device_string =
        reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(eglGetProcAddress("eglQueryDeviceStringEXT"));
    const bool enumerate = (has_extension(client, "EGL_EXT_device_enumeration") || has_extension(client, "EGL_EXT_device_base")) &&
                           has_extension(client, "EGL_EXT_platform_device") && query_devices && query_device_string;
    if (enumerate) {
        EGLDeviceEXT devices[16];
        EGLint count = 0;
        if (!query_devices(16, devices, &count)) count = 0;
        for (EGLint i = 0; i < count; ++i) {
            const char* extensions = query_device_string(devices[i], EGL_EXTENSIONS);
            const bool is_software = has_extension(extensions, "EGL_MESA_device_software");
            std::string origin = "EGL device " + std::to_string(i) + " of " + std::to_string(count);
            if (has_extension(extensions, "EGL_EXT_device_drm")) {
                const char* file = query_device_string(devices[i], EGL_DRM_DEVICE_FILE_EXT);
                if (file) origin += std::string(" (") + file + ")";
            }
            if (is_software) origin += " (software)";
            (is_software ? software : hardware).push_back({EGL_PLATFORM_DEVICE_EXT, devices[i], origin});
        }
    }
    std::vector<Candidate> candidates = hardware;
    if (!hardware_only) {
        candidates.insert(candidates.end(), software.begin(), software.end());
        if (has_extension(client, "EGL_MESA_platform_surfaceless"))
            candidates.push_back({EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, "EGL surfaceless Mesa platform"});
    }

    std::string reasons;
    for (const Candidate& candidate : candidates) {
        auto context = std::make_unique<EglContext>();
        std::string why;
        if (context->create(get_platform_display, candidate, &why)) return context;
        reasons += (reasons.empty() ? "" : "; ") + candidate.origin + ": " + why;
    }
    if (candidates.empty())
        *error = hardware_only ? "EGL lists no hardware device (EGL_EXT_platform_device)"
                               : "EGL offers neither EGL_EXT_platform_device devices nor EGL_MESA_platform_surfaceless";
    else
        *error = reasons;
    return nullptr;
}

}  // namespace opal::hosts
