#include "structs.h"

#include <cmath>

namespace opal::core {

Result check_not_null(const Context* context, const void* pointer, const char* argument) {
    if (pointer) return OPAL_OK;
    return fail(context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT, "%s must not be NULL", argument);
}

static Result check_header(const Context* context, const void* pointer, uint32_t type, size_t min_size,
                           const char* argument, opal_struct_header* header) {
    OPAL_TRY(check_not_null(context, pointer, argument));
    std::memcpy(header, pointer, sizeof(*header));
    if (header->type != type)
        return fail(context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_WRONG_STRUCT_TYPE,
                    "%s->header.type is %u, expected %u", argument, header->type, type);
    if (header->size < min_size)
        return fail(context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_WRONG_STRUCT_SIZE,
                    "%s->header.size is %u, smaller than the %zu bytes every version of this struct has", argument,
                    header->size, min_size);
    if (header->size > (1u << 20))
        return fail(context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_WRONG_STRUCT_SIZE,
                    "%s->header.size is %u, implausibly large", argument, header->size);
    return OPAL_OK;
}

Result read_struct_bytes(const Context* context, const void* pointer, uint32_t type, size_t min_size, size_t full_size,
                         const char* argument, void* out) {
    opal_struct_header header;
    OPAL_TRY(check_header(context, pointer, type, min_size, argument, &header));
    const auto* bytes = static_cast<const unsigned char*>(pointer);
    for (size_t i = full_size; i < header.size; ++i) {
        if (bytes[i] != 0)
            return fail(context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_WRONG_STRUCT_SIZE,
                        "%s->header.size is %u but this library knows %zu bytes and byte %zu is not zero: the caller "
                        "uses fields of a newer Opal",
                        argument, header.size, full_size, i);
    }
    std::memcpy(out, pointer, header.size < full_size ? header.size : full_size);
    return OPAL_OK;
}

Result check_output_struct(const Context* context, const void* pointer, uint32_t type, size_t min_size,
                           const char* argument) {
    opal_struct_header header;
    return check_header(context, pointer, type, min_size, argument, &header);
}

Result walk_chain(const Context* context, const void* next, const char* argument, const uint32_t* allowed,
                  uint32_t allowed_count, const void** found) {
    for (uint32_t i = 0; i < allowed_count; ++i) found[i] = nullptr;
    int depth = 0;
    for (const void* item = next; item; ++depth) {
        if (depth >= 64)
            return fail(context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT,
                        "%s chain is longer than 64 structs (a cycle?)", argument);
        opal_struct_header header;
        std::memcpy(&header, item, sizeof(header));
        uint32_t index = allowed_count;
        for (uint32_t i = 0; i < allowed_count; ++i)
            if (allowed[i] == header.type) index = i;
        if (index == allowed_count)
            return fail(context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT,
                        "%s chain holds a struct of type %u, which this function does not accept", argument,
                        header.type);
        if (found[index])
            return fail(context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT,
                        "%s chain holds two structs of type %u", argument, header.type);
        found[index] = item;
        item = header.next;
    }
    return OPAL_OK;
}

Result check_bool(const Context* context, uint32_t value, const char* argument) {
    if (value <= 1) return OPAL_OK;
    return fail(context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE,
                "%s is %u; booleans are 0 or 1", argument, value);
}

Result check_enum(const Context* context, uint32_t value, uint32_t count, const char* argument) {
    if (value < count) return OPAL_OK;
    return fail(context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE,
                "%s is %u, outside the %u defined values", argument, value, count);
}

Result check_finite(const Context* context, const float* values, uint32_t count, const char* argument) {
    for (uint32_t i = 0; i < count; ++i)
        if (!std::isfinite(values[i]))
            return fail(context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NOT_FINITE,
                        "%s[%u] is not finite (%g)", argument, i, double(values[i]));
    return OPAL_OK;
}

}  // namespace opal::core
