// Internal result type and error reporting shared by every layer below the C ABI.
#pragma once

#include <opal/opal.h>

#include <cstdarg>

namespace opal::core {

using Result = opal_result;

class Context;

// Records a failure: formats the message (printf-style), stores it in the calling thread's
// last-error slot and sends it to the context's log callback (when a context is known).
// Returns `result` so call sites can write `return fail(...)`.
Result fail(const Context* context, Result result, uint32_t id, const char* format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

// Same, from a va_list.
Result fail_v(const Context* context, Result result, uint32_t id, const char* format, va_list args);

// Logs a non-error message to the context's callback (no last-error change).
void log(const Context* context, opal_log_severity severity, uint32_t id, const char* format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

const char* last_error_message();
uint32_t last_message_id();

}  // namespace opal::core

// libopal's per-thread last error, written by Opal's other libraries (libopal_bake keeps its own
// copy of the core, compiled with OPAL_FORWARD_ERRORS, whose failures land here so that the
// host's opal_get_last_error_message sees them). Exported by libopal for them; not part of the
// public ABI (no public header declares it).
extern "C" OPAL_API void opal_internal_set_last_error(uint32_t message_id, const char* message);

// Propagates a failing Result to the caller.
#define OPAL_TRY(expr)                                   \
    do {                                                 \
        ::opal::core::Result opal_try_result_ = (expr);  \
        if (opal_try_result_ != OPAL_OK) return opal_try_result_; \
    } while (0)
