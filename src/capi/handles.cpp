#include "capi/handles.h"

#include "diagnostics/test_scenes.h"

#include <cstdio>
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
    HandleKind kind;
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

const char* handle_kind_name(HandleKind kind) {
    switch (kind) {
        case HandleKind::Context: return "opal_context";
        case HandleKind::Backend: return "opal_backend";
        case HandleKind::PrtLighting: return "opal_prt_lighting";
        case HandleKind::PrtAsset: return "opal_prt_asset";
        case HandleKind::ParticleRenderer: return "opal_particle_renderer";
        case HandleKind::ParticleSystem: return "opal_particle_system";
        case HandleKind::Count: break;
    }
    return "opal handle";
}

void register_handle(const void* handle, HandleKind kind, const void* owner) {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    r.live[handle] = Entry{kind, owner};
}

uint32_t count_owned(const void* owner, char* description, size_t description_size) {
    constexpr uint32_t kinds = static_cast<uint32_t>(HandleKind::Count);
    uint32_t counts[kinds] = {};
    uint32_t total = 0;
    {
        Registry& r = registry();
        std::lock_guard<std::mutex> lock(r.mutex);
        for (const auto& [handle, entry] : r.live)
            if (entry.owner == owner && owner) {
                ++counts[static_cast<uint32_t>(entry.kind)];
                ++total;
            }
    }
    if (description && description_size > 0) {
        description[0] = '\0';
        size_t used = 0;
        for (uint32_t k = 0; k < kinds; ++k) {
            if (!counts[k] || used >= description_size) continue;
            const int n = std::snprintf(description + used, description_size - used, "%s%u %s", used ? ", " : "",
                                        counts[k], handle_kind_name(static_cast<HandleKind>(k)));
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

bool is_live(const void* handle, HandleKind kind) {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    auto it = r.live.find(handle);
    return it != r.live.end() && it->second.kind == kind;
}

core::Result check_context(opal_context context, const char* argument) {
    if (!context)
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT, "%s must not be NULL",
                          argument);
    if (!is_live(context, HandleKind::Context))
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_HANDLE,
                          "%s (%p) is not a live opal_context: destroyed, or not made by opal_context_create",
                          argument, static_cast<const void*>(context));
    return OPAL_OK;
}

core::Result check_backend(opal_backend backend, const char* argument) {
    if (!backend)
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT, "%s must not be NULL",
                          argument);
    if (!is_live(backend, HandleKind::Backend))
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_HANDLE,
                          "%s (%p) is not a live opal_backend: destroyed, or not made by opal_backend_create_*",
                          argument, static_cast<const void*>(backend));
    return OPAL_OK;
}

rhi::Device* device_of(opal_backend backend) {
    return is_live(backend, HandleKind::Backend) ? backend->device.get() : nullptr;
}

core::Context* context_of(opal_backend backend) {
    return is_live(backend, HandleKind::Backend) ? &backend->context->core : nullptr;
}

}  // namespace opal::capi
