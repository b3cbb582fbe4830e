// The *_defaults entry points. Each struct has two: opal_X_defaults_sized(desc, size), which
// the header's opal_X_defaults(desc) macro calls with sizeof(X) as the caller compiled it, and
// the plain opal_X_defaults symbol, kept for binaries built against headers that called it
// directly (version 0.1), which writes the struct's first-release size. Either way Opal writes
// exactly the caller's bytes: never past a shorter (older) struct, and zeros past the library's
// own end for a longer (newer) one.
#pragma once

#include "core/structs.h"

#include <opal/opal.h>

#include <algorithm>
#include <cstddef>
#include <cstring>

namespace opal::capi {

// The largest struct size a caller may pass (a guard against a garbage size, not a format rule).
constexpr uint32_t kMaxDefaultsSize = 1u << 20;

template <typename T, typename Fill>
opal_result write_defaults(T* desc, uint32_t size, size_t first_release_size, uint32_t type,
                           const char* function, Fill&& fill) {
    if (!desc)
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                          "%s: desc must not be NULL", function);
    if (size < first_release_size || size > kMaxDefaultsSize)
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_WRONG_STRUCT_SIZE,
                          "%s: size is %u; this struct is at least %zu bytes (its first release) and Opal knows %zu",
                          function, size, first_release_size, sizeof(T));
    T full{};
    full.header.type = type;
    full.header.size = size;
    fill(full);
    std::memcpy(desc, &full, std::min<size_t>(size, sizeof(T)));
    if (size > sizeof(T)) std::memset(reinterpret_cast<unsigned char*>(desc) + sizeof(T), 0, size - sizeof(T));
    return OPAL_OK;
}

// No fields beyond the header to set.
struct NoDefaults {
    template <typename T>
    void operator()(T&) const {}
};

}  // namespace opal::capi

// Defines both entry points of `name` for struct `T` of structure type `type`, whose first
// release was `first_release` bytes; the last argument (a callable taking T&, commas allowed)
// sets the non-zero defaults.
#define OPAL_DEFINE_DEFAULTS(name, T, type, first_release, ...)                                          \
    OPAL_API opal_result name##_sized(T* desc, uint32_t size) {                                          \
        return ::opal::capi::write_defaults(desc, size, first_release, type, #name, __VA_ARGS__);        \
    }                                                                                                    \
    OPAL_API opal_result(name)(T * desc) {                                                               \
        return ::opal::capi::write_defaults(desc, uint32_t(first_release), first_release, type, #name,   \
                                            __VA_ARGS__);                                                \
    }
