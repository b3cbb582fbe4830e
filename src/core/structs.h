// Reading the C ABI's input structs safely: header checks, size-tolerant copies, chains, and
// the value checks every entry point shares. Each failure names the argument in its message.
#pragma once

#include "result.h"

#include <opal/opal.h>

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace opal::core {

class Context;

// Checks `pointer` is a struct of `type` whose header size is at least `min_size` (the size of
// the struct's first public release) and whose bytes past sizeof(T), if any, are zero; then
// copies it into `*out`. Fields a smaller (older) caller did not know stay value-initialised,
// i.e. take their defaults.
Result read_struct_bytes(const Context* context, const void* pointer, uint32_t type, size_t min_size, size_t full_size,
                         const char* argument, void* out);

template <typename T>
Result read_struct(const Context* context, const void* pointer, uint32_t type, size_t min_size,
                   const char* argument, T* out) {
    *out = T{};
    return read_struct_bytes(context, pointer, type, min_size, sizeof(T), argument, out);
}

// Checks an output struct the caller provides (header.type and size set by the caller).
Result check_output_struct(const Context* context, const void* pointer, uint32_t type, size_t min_size,
                           const char* argument);

// Walks the `next` chain starting at `next`. Every element must have one of the `allowed`
// types (else OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT) and appear at most once; found[i] receives
// the element of type allowed[i] or nullptr. Chains longer than 64 are rejected as cyclic.
Result walk_chain(const Context* context, const void* next, const char* argument, const uint32_t* allowed,
                  uint32_t allowed_count, const void** found);

Result check_not_null(const Context* context, const void* pointer, const char* argument);
Result check_bool(const Context* context, uint32_t value, const char* argument);
Result check_enum(const Context* context, uint32_t value, uint32_t count, const char* argument);
Result check_finite(const Context* context, const float* values, uint32_t count, const char* argument);

}  // namespace opal::core
