#include "result.h"

#include "context.h"

#include <cstdio>
#include <string>

namespace opal::core {
namespace {

struct LastError {
    std::string message;
    uint32_t id = OPAL_MESSAGE_NONE;
};

LastError& last_error() {
    thread_local LastError error;
    return error;
}

}  // namespace

void store_last_error(uint32_t id, const char* text) {
    LastError& error = last_error();
    try {
        error.message = text;
    } catch (...) {
        error.message.clear();
    }
    error.id = id;
}

Result fail_v(const Context* context, Result result, uint32_t id, const char* format, va_list args) {
    char text[1024];
    std::vsnprintf(text, sizeof(text), format, args);
#if defined(OPAL_FORWARD_ERRORS)
    opal_internal_set_last_error(id, text);
#else
    store_last_error(id, text);
#endif
    if (context) context->deliver(OPAL_LOG_SEVERITY_ERROR, id, text);
    return result;
}

Result fail(const Context* context, Result result, uint32_t id, const char* format, ...) {
    va_list args;
    va_start(args, format);
    fail_v(context, result, id, format, args);
    va_end(args);
    return result;
}

void log(const Context* context, opal_log_severity severity, uint32_t id, const char* format, ...) {
    if (!context) return;
    char text[1024];
    va_list args;
    va_start(args, format);
    std::vsnprintf(text, sizeof(text), format, args);
    va_end(args);
    context->deliver(severity, id, text);
}

const char* last_error_message() { return last_error().message.c_str(); }
uint32_t last_message_id() { return last_error().id; }

}  // namespace opal::core

#if !defined(OPAL_FORWARD_ERRORS)
extern "C" OPAL_API void opal_internal_set_last_error(uint32_t message_id, const char* message) {
    opal::core::store_last_error(message_id, message ? message : "");
}
#endif
