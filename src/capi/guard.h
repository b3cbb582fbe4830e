// Keeps C++ exceptions from crossing the C ABI: every exported function runs its body through
// guarded(), which turns std::bad_alloc into OUT_OF_MEMORY and anything else into
// BACKEND_ERROR, each with a message.
#pragma once

#include "core/result.h"

#include <exception>
#include <new>

namespace opal::capi {

template <typename Body>
opal_result guarded(const char* function, Body&& body) noexcept {
    try {
        return body();
    } catch (const std::bad_alloc&) {
        return core::fail(nullptr, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY, "%s: out of host memory",
                          function);
    } catch (const std::exception& e) {
        return core::fail(nullptr, OPAL_ERROR_BACKEND_ERROR, OPAL_MESSAGE_BACKEND_CALL_FAILED, "%s: %s", function,
                          e.what());
    } catch (...) {
        return core::fail(nullptr, OPAL_ERROR_BACKEND_ERROR, OPAL_MESSAGE_BACKEND_CALL_FAILED,
                          "%s: unknown internal error", function);
    }
}

}  // namespace opal::capi
