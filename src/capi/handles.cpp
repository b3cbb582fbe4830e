#include "capi/handles.h"

#include "diagnostics/test_scenes.h"

#include <mutex>
#include <unordered_map>

opal_backend_t::~opal_backend_t() {
    // Module objects hold device resources: release them before the device.
    test_scenes.reset();
    device.reset();
}

namespace opal::capi {
namespace {

struct Registry {
    std::mutex mutex;
    std::unordered_map<const void*, HandleKind> live;
};

Registry& registry() {
    static Registry* instance = new Registry();  // never destroyed: handles may outlive statics
    return *instance;
}

}  // namespace

void register_handle(const void* handle, HandleKind kind) {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    r.live[handle] = kind;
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
    return it != r.live.end() && it->second == kind;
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
