#include "capi/handles.h"

#include "diagnostics/test_scenes.h"

#include <cstdio>
#include <cstring>
#include <utility>
#include <mutex>
#include <unordered_map>

opal_backend_t::~opal_backend_t() {
    // Module objects hold device resources: release them before the device.
    test_scenes.reset();
    device.reset();
}

namespace opal::capi {
namespace {

struct Entry {
    const HandleKind* kind;
    const void* owner;
};

struct Registry {
    std::mutex mutex;
    std::unordered_map<const void*, Entry> live;
};

Registry& registry() {
    static Registry* instance = new Registry();  // never destroyed: handles may outlive statics
    return *instance;
}

}  // namespace

const HandleKind kContextHandle = {"opal_context", "opal_context_create"};
const HandleKind kBackendHandle = {"opal_backend", "opal_backend_create_*"};

void register_handle(const void* handle, const HandleKind& kind, const void* owner) {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    r.live[handle] = Entry{&kind, owner};
}

uint32_t count_owned(const void* owner, char* description, size_t description_size) {
    // Few kinds and few live handles per owner: a small list keeps the order stable.
    constexpr size_t kMaxKinds = 32;
    const HandleKind* kinds[kMaxKinds] = {};
    uint32_t counts[kMaxKinds] = {};
    size_t kind_count = 0;
    uint32_t total = 0;
    {
        Registry& r = registry();
        std::lock_guard<std::mutex> lock(r.mutex);
        for (const auto& [handle, entry] : r.live) {
            if (entry.owner != owner || !owner) continue;
            ++total;
            size_t k = 0;
            while (k < kind_count && kinds[k] != entry.kind) ++k;
            if (k == kind_count && kind_count < kMaxKinds) kinds[kind_count++] = entry.kind;
            if (k < kind_count) ++counts[k];
        }
    }
    // Name the kinds alphabetically, so the message does not depend on hash order.
    for (size_t i = 1; i < kind_count; ++i)
        for (size_t j = i; j > 0 && std::strcmp(kinds[j - 1]->type_name, kinds[j]->type_name) > 0; --j) {
            std::swap(kinds[j - 1], kinds[j]);
            std::swap(counts[j - 1], counts[j]);
        }
    if (description && description_size > 0) {
        description[0] = '\0';
        size_t used = 0;
        for (size_t k = 0; k < kind_count && used < description_size; ++k) {
            const int n = std::snprintf(description + used, description_size - used, "%s%u %s", used ? ", " : "",
                                        counts[k], kinds[k]->type_name);
            if (n > 0) used += size_t(n);
        }
    }
    return total;
}

void unregister_handle(const void* handle) {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    r.live.erase(handle);
}

bool is_live(const void* handle, const HandleKind& kind) {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    auto it = r.live.find(handle);
    return it != r.live.end() && it->second.kind == &kind;
}

core::Result check_handle(const void* handle, const HandleKind& kind, const char* argument) {
    if (!handle)
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT, "%s must not be NULL",
                          argument);
    if (!is_live(handle, kind))
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_HANDLE,
                          "%s (%p) is not a live %s: destroyed, or not made by %s", argument, handle, kind.type_name,
                          kind.made_by);
    return OPAL_OK;
}

core::Result check_context(opal_context context, const char* argument) {
    return check_handle(context, kContextHandle, argument);
}

core::Result check_backend(opal_backend backend, const char* argument) {
    return check_handle(backend, kBackendHandle, argument);
}

rhi::Device* device_of(opal_backend backend) {
    return is_live(backend, kBackendHandle) ? backend->device.get() : nullptr;
}

core::Context* context_of(opal_backend backend) {
    return is_live(backend, kBackendHandle) ? &backend->context->core : nullptr;
}

}  // namespace opal::capi
