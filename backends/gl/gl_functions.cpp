#include "backends/gl/gl_functions.h"

#include "core/context.h"

namespace opal::backends::gl {

core::Result load_gl_functions(const core::Context* context, opal_gl_get_proc_address get_proc_address,
                               void* user_data, GlFunctions* out) {
    if (!get_proc_address)
        return core::fail(context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                          "desc->get_proc_address must not be NULL");
    GlFunctions functions;
    // Each lookup is converted from the loader's void* to the exact PFN type: function and data
    // pointers have the same representation on every platform GL runs on (POSIX requires it for
    // dlsym), and the loader contract is void* by design.
#define OPAL_GL_LOAD_FUNCTION(name, type)                                                                  \
    {                                                                                                      \
        void* address = get_proc_address("gl" #name, user_data);                                           \
        if (!address)                                                                                      \
            return core::fail(context, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_MISSING_FUNCTION,              \
                              "the GL loader returned NULL for gl" #name ", which Opal's GL 4.5 backend needs"); \
        functions.name = reinterpret_cast<type>(address);                                                  \
    }
    OPAL_GL_FUNCTIONS(OPAL_GL_LOAD_FUNCTION)
#undef OPAL_GL_LOAD_FUNCTION
    *out = functions;
    return OPAL_OK;
}

const char* gl_error_name(GLenum error) {
    switch (error) {
        case GL_NO_ERROR: return "GL_NO_ERROR";
        case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
        case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
        case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
        case GL_INVALID_FRAMEBUFFER_OPERATION: return "GL_INVALID_FRAMEBUFFER_OPERATION";
        case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
        case GL_STACK_UNDERFLOW: return "GL_STACK_UNDERFLOW";
        case GL_STACK_OVERFLOW: return "GL_STACK_OVERFLOW";
        case GL_CONTEXT_LOST: return "GL_CONTEXT_LOST";
        default: return nullptr;
    }
}

}  // namespace opal::backends::gl
