// C ABI: version, results, last error and contexts.
#include "capi/defaults.h"
#include "capi/guard.h"
#include "capi/handles.h"
#include "core/structs.h"

#include <opal/opal.h>

#include <cstring>

using namespace opal;

extern "C" {

OPAL_API uint32_t opal_get_version(void) { return OPAL_HEADER_VERSION; }

OPAL_API const char* opal_result_string(opal_result result) {
    switch (result) {
        case OPAL_OK: return "OPAL_OK";
        case OPAL_ERROR_INVALID_ARGUMENT: return "OPAL_ERROR_INVALID_ARGUMENT";
        case OPAL_ERROR_UNSUPPORTED: return "OPAL_ERROR_UNSUPPORTED";
        case OPAL_ERROR_OUT_OF_MEMORY: return "OPAL_ERROR_OUT_OF_MEMORY";
        case OPAL_ERROR_VERSION_MISMATCH: return "OPAL_ERROR_VERSION_MISMATCH";
        case OPAL_ERROR_BACKEND_ERROR: return "OPAL_ERROR_BACKEND_ERROR";
        case OPAL_ERROR_DEVICE_LOST: return "OPAL_ERROR_DEVICE_LOST";
        case OPAL_ERROR_CORRUPT_DATA: return "OPAL_ERROR_CORRUPT_DATA";
        case OPAL_ERROR_IO: return "OPAL_ERROR_IO";
        case OPAL_ERROR_CANCELLED: return "OPAL_ERROR_CANCELLED";
        case OPAL_ERROR_INVALID_STATE: return "OPAL_ERROR_INVALID_STATE";
        default: return "OPAL_ERROR_UNKNOWN";
    }
}

OPAL_API const char* opal_get_last_error_message(void) { return core::last_error_message(); }

OPAL_API uint32_t opal_get_last_message_id(void) { return core::last_message_id(); }

OPAL_DEFINE_DEFAULTS(opal_context_desc_defaults, opal_context_desc, OPAL_STRUCTURE_TYPE_CONTEXT_DESC,
                     sizeof(opal_context_desc), [](opal_context_desc& d) {
                         d.header_version = OPAL_HEADER_VERSION;
                         d.log_min_severity = OPAL_LOG_SEVERITY_DEBUG;
                     })

OPAL_API opal_result opal_context_create(const opal_context_desc* desc, opal_context* out) {
    return capi::guarded("opal_context_create", [&]() -> opal_result {
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        *out = nullptr;
        opal_context_desc copy;
        OPAL_TRY(core::read_struct(nullptr, desc, OPAL_STRUCTURE_TYPE_CONTEXT_DESC, sizeof(opal_context_desc), "desc",
                                   &copy));
        const uint32_t* allowed = nullptr;
        const void* found = nullptr;
        OPAL_TRY(core::walk_chain(nullptr, copy.header.next, "desc->header.next", allowed, 0, &found));
        if (copy.header_version == 0)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_VERSION_MISMATCH,
                              "desc->header_version is 0; set it to OPAL_HEADER_VERSION");
        if (OPAL_VERSION_GET_MAJOR(copy.header_version) != OPAL_VERSION_MAJOR)
            return core::fail(nullptr, OPAL_ERROR_VERSION_MISMATCH, OPAL_MESSAGE_VERSION_MISMATCH,
                              "desc->header_version is %u.%u.%u but the runtime is %u.%u.%u: major versions differ",
                              OPAL_VERSION_GET_MAJOR(copy.header_version), OPAL_VERSION_GET_MINOR(copy.header_version),
                              OPAL_VERSION_GET_PATCH(copy.header_version), OPAL_VERSION_MAJOR, OPAL_VERSION_MINOR,
                              OPAL_VERSION_PATCH);
        OPAL_TRY(core::check_enum(nullptr, copy.log_min_severity, 4, "desc->log_min_severity"));
        if ((copy.allocate == nullptr) != (copy.free == nullptr))
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                              "desc->allocate and desc->free must both be set or both be NULL");

        core::Allocator allocator(copy.allocate, copy.free, copy.allocator_user_data);
        void* memory = allocator.allocate_bytes(sizeof(opal_context_t), alignof(opal_context_t));
        if (!memory)
            return core::fail(nullptr, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY,
                              "opal_context_create: the allocate callback returned NULL for %zu bytes",
                              sizeof(opal_context_t));
        auto* context = new (memory) opal_context_t(copy);
        capi::register_handle(context, capi::kContextHandle, nullptr);
        core::log(&context->core, OPAL_LOG_SEVERITY_INFO, OPAL_MESSAGE_CONTEXT_CREATED, "Opal %u.%u.%u context created",
                  OPAL_VERSION_MAJOR, OPAL_VERSION_MINOR, OPAL_VERSION_PATCH);
        *out = context;
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_context_destroy(opal_context context) {
    return capi::guarded("opal_context_destroy", [&]() -> opal_result {
        OPAL_TRY(capi::check_context(context, "context"));
        char alive[256];
        if (capi::count_owned(context, alive, sizeof(alive)) != 0)
            return core::fail(&context->core, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_OBJECTS_STILL_ALIVE,
                              "objects created from this context are still alive (%s); destroy them first", alive);
        capi::unregister_handle(context);
        core::Allocator allocator = context->core.allocator();
        context->~opal_context_t();
        allocator.free_bytes(context, sizeof(opal_context_t));
        return OPAL_OK;
    });
}

}  // extern "C"
