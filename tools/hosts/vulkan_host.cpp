// The headless Vulkan test host: plays a game engine that owns its Vulkan 1.3 instance, device,
// queue, render targets and frame command buffers, with the validation layer watching every
// call (Opal's and its own). Test/tool code: it links the Vulkan loader; libopal does not.
#include "hosts/host.h"
#include "common/reference_math.h"

#include <opal/opal_vulkan.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <mutex>

namespace opal::hosts {

// Fills `desc` with a Vulkan host's handles (for tests that create the RHI device directly).
// Returns false when `host` is not a Vulkan host.
bool vulkan_host_backend_desc(Host& host, opal_vulkan_backend_desc* desc);

namespace {

#define HOST_CHECK(call)                                                                     \
    do {                                                                                     \
        VkResult host_result_ = (call);                                                      \
        if (host_result_ != VK_SUCCESS) return fail(#call " failed", host_result_);          \
    } while (0)

// Best-practices warnings about the test host's OWN Vulkan calls that it accepts, each with the
// reason. They are ignored only while the host itself is calling Vulkan (OwnCalls below), never
// during an Opal call: whatever Opal's code causes is counted and fails the test.
struct AcceptedWarning {
    const char* id;  // the message id without the "UNASSIGNED-" older layers put in front
    const char* reason;
};
constexpr AcceptedWarning kAcceptedHostWarnings[] = {
    {"BestPractices-vkCreateInstance-specialuse-extension-debugging",
     "VK_EXT_debug_utils is a debugging extension, and enabling it is the point of a host whose tests must "
     "see every validation message"},
    {"BestPractices-vkAllocateMemory-small-allocation",
     "each of the host's small targets, textures and staging buffers has its own allocation, so every test "
     "frees exactly what it made; an engine would sub-allocate them (as Opal does)"},
    {"BestPractices-vkBindMemory-small-dedicated-allocation", "the same allocations, bound whole"},
};

bool accepted_host_warning(const char* id) {
    if (!id) return false;
    if (std::strncmp(id, "UNASSIGNED-", 11) == 0) id += 11;
    for (const AcceptedWarning& accepted : kAcceptedHostWarnings)
        if (std::strcmp(id, accepted.id) == 0) return true;
    return false;
}

// The stages and accesses of the host's own use of an image in `layout` (the host only ever
// clears, copies, samples or attaches its images); for its barriers.
struct Scope {
    VkPipelineStageFlags stages;
    VkAccessFlags access;
};
Scope host_scope(VkImageLayout layout) {
    switch (layout) {
        case VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL: return {VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT};
        case VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL: return {VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT};
        case VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL:
            return {VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                    VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT};
        case VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL:
            return {VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
                    VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT};
        case VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL:
            return {VK_PIPELINE_STAGE_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT |
                        VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                    VK_ACCESS_SHADER_READ_BIT};
        default: return {VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0};  // UNDEFINED: nothing to wait for
    }
}

struct Image {
    VkImage image = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkImageView view = VK_NULL_HANDLE;
    VkFormat format = VK_FORMAT_UNDEFINED;
    VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;  // after the last submitted host work
    VkImageAspectFlags aspects = 0;                    // every aspect, for layout transitions
};

// One host image as Opal takes it: from the layout it is in now to `after`.
opal_vulkan_image describe_image(const Image& image, VkImageLayout after, uint32_t width, uint32_t height) {
    opal_vulkan_image out = {};
    out.image = image.image;
    out.view = image.view;
    out.format = image.format;
    out.layout_before = image.layout;
    out.layout_after = after;
    out.width = width;
    out.height = height;
    return out;
}

class VulkanHost final : public Host {
public:
    ~VulkanHost() override { destroy(); }

    bool initialize();

    opal_backend_type type() const override { return OPAL_BACKEND_TYPE_VULKAN; }
    std::string description() const override {
        return "Vulkan " + std::to_string(VK_API_VERSION_MAJOR(properties_.apiVersion)) + "." +
               std::to_string(VK_API_VERSION_MINOR(properties_.apiVersion)) + " / " + properties_.deviceName;
    }

    opal_result create_backend(opal_context context, opal_backend* out) override {
        opal_vulkan_backend_desc desc;
        opal_result result = opal_vulkan_backend_desc_defaults(&desc);
        if (result != OPAL_OK) return result;
        fill_backend_desc(&desc);
        return opal_backend_create_vulkan(context, &desc, out);
    }

    void fill_backend_desc(opal_vulkan_backend_desc* desc) const {
        desc->instance = instance_;
        desc->physical_device = physical_device_;
        desc->device = device_;
        desc->queue_family_index = queue_family_;
        desc->queue = queue_;
        desc->get_instance_proc_addr = vkGetInstanceProcAddr;
        desc->allocation_callbacks = nullptr;
        desc->pipeline_cache = VK_NULL_HANDLE;
        // Like an engine: frames are paced, however many slots a test uses.
        desc->frames_in_flight = kMaxSlots;
    }

    bool create_targets(uint32_t width, uint32_t height, ColorFormat color, DepthFormat depth) override;
    bool clear_targets(const float color[4], float depth) override;
    bool write_depth(const std::vector<float>& depth) override;
    const void* begin_frame() override;
    bool end_frame() override;
    bool set_slot_count(uint32_t count) override;
    uint32_t slot_count() const override { return uint32_t(slots_.size()); }
    bool select_slot(uint32_t slot) override;
    bool end_frame_async() override;
    const void* other_slot_targets(uint32_t slot) override;
    bool read_color(std::vector<float>* rgba) override;
    bool read_depth(std::vector<float>* depth) override;

    uint64_t create_geometry_buffer(const void* data, size_t size) override {
        GeometryBuffer buffer;
        void* mapped = nullptr;
        if (!create_buffer(size, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_INDEX_BUFFER_BIT, &buffer.buffer,
                           &buffer.memory, &mapped))
            return 0;
        std::memcpy(mapped, data, size);  // coherent memory: visible to the next submission
        geometry_.push_back(buffer);
        return uint64_t(reinterpret_cast<uintptr_t>(buffer.buffer));
    }
    HostTexture create_texture_3d(uint32_t width, uint32_t height, uint32_t depth, VolumeFormat format,
                                  const float* texels, bool flat) override;
    void destroy_texture_3d(const HostTexture& texture) override {
        for (size_t i = 0; i < textures_.size(); ++i)
            if (uint64_t(reinterpret_cast<uintptr_t>(textures_[i].image)) == texture.vk_image) {
                vkDeviceWaitIdle(device_);
                destroy_image(&textures_[i]);
                textures_.erase(textures_.begin() + long(i));
                return;
            }
    }
    void destroy_geometry_buffer(uint64_t handle) override {
        for (size_t i = 0; i < geometry_.size(); ++i)
            if (uint64_t(reinterpret_cast<uintptr_t>(geometry_[i].buffer)) == handle) {
                vkDeviceWaitIdle(device_);
                vkDestroyBuffer(device_, geometry_[i].buffer, nullptr);
                vkFreeMemory(device_, geometry_[i].memory, nullptr);
                geometry_.erase(geometry_.begin() + long(i));
                return;
            }
    }


private:
    static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                     VkDebugUtilsMessageTypeFlagsEXT,
                                                     const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
        auto* host = static_cast<VulkanHost*>(user);
        if (host->own_calls_ > 0 && data && accepted_host_warning(data->pMessageIdName)) return VK_FALSE;
        const char* text = data && data->pMessage ? data->pMessage : "(no message)";
        host->record_debug_message(severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT ? "[error] " : "[warning] ",
                                   text, std::strlen(text));
        return VK_FALSE;
    }

    // Marks the host's own Vulkan work (not Opal's) for the accepted warnings above.
    struct OwnCalls {
        explicit OwnCalls(VulkanHost& host) : host_(host) { ++host_.own_calls_; }
        ~OwnCalls() { --host_.own_calls_; }
        VulkanHost& host_;
    };
    std::atomic<int> own_calls_{0};

    bool fail(const std::string& what, VkResult result = VK_SUCCESS) {
        error_ = what;
        if (result != VK_SUCCESS) error_ += " (VkResult " + std::to_string(int(result)) + ")";
        return false;
    }
    bool pick_physical_device();
    bool create_image(uint32_t width, uint32_t height, VkFormat format, bool depth, Image* out);
    void destroy_image(Image* image);
    void destroy_targets() {
        destroy_image(&color_);
        destroy_image(&depth_);
    }
    void destroy();
    // One-shot host work on the host's own command buffer, submitted and waited on.
    bool begin_commands();
    bool submit_commands();
    bool create_commands(VkCommandPool* pool, VkCommandBuffer* commands);
    void transition(Image& image, VkImageLayout next);
    bool create_buffer(VkDeviceSize size, VkBufferUsageFlags usage, VkBuffer* buffer, VkDeviceMemory* memory,
                       void** mapped);
    struct GeometryBuffer {
        VkBuffer buffer = VK_NULL_HANDLE;
        VkDeviceMemory memory = VK_NULL_HANDLE;
    };
    std::vector<GeometryBuffer> geometry_;  // create_geometry_buffer's
    std::vector<Image> textures_;           // create_texture_3d's
    bool read_image(Image& image, VkImageAspectFlags aspect, uint32_t texel_bytes, std::vector<unsigned char>* bytes);
    uint32_t memory_type(uint32_t bits, VkMemoryPropertyFlags flags) const;

    VkInstance instance_ = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    VkPhysicalDevice physical_device_ = VK_NULL_HANDLE;
    VkPhysicalDeviceProperties properties_ = {};
    VkPhysicalDeviceMemoryProperties memory_properties_ = {};
    VkDevice device_ = VK_NULL_HANDLE;
    uint32_t queue_family_ = 0;
    VkQueue queue_ = VK_NULL_HANDLE;
    VkCommandPool pool_ = VK_NULL_HANDLE;  // the current slot's, holding only commands_
    VkCommandBuffer commands_ = VK_NULL_HANDLE;
    VkFence fence_ = VK_NULL_HANDLE;
    Image color_, depth_;
    ColorFormat color_format_ = ColorFormat::RGBA8;
    DepthFormat depth_format_ = DepthFormat::Depth32F;
    opal_vulkan_frame_targets targets_ = {};
    opal_vulkan_frame_targets other_targets_ = {};  // other_slot_targets'
    bool frame_open_ = false;
    bool pending_ = false;  // the current slot's command buffer was submitted and not yet waited for
    uint64_t frame_counter_ = 0;

    // The slots' own state; the current slot's lives in the members above while it is current.
    struct Slot {
        VkCommandPool pool = VK_NULL_HANDLE;
        VkCommandBuffer commands = VK_NULL_HANDLE;
        VkFence fence = VK_NULL_HANDLE;
        bool pending = false;
        Image color, depth;
        uint32_t width = 0, height = 0;
        ColorFormat color_format = ColorFormat::RGBA8;
        DepthFormat depth_format = DepthFormat::Depth32F;
    };
    std::vector<Slot> slots_;
    uint32_t current_slot_ = 0;
    void store_slot(Slot& slot) const {
        slot.pool = pool_;
        slot.commands = commands_;
        slot.fence = fence_;
        slot.pending = pending_;
        slot.color = color_;
        slot.depth = depth_;
        slot.width = width_;
        slot.height = height_;
        slot.color_format = color_format_;
        slot.depth_format = depth_format_;
    }
    void load_slot(const Slot& slot) {
        pool_ = slot.pool;
        commands_ = slot.commands;
        fence_ = slot.fence;
        pending_ = slot.pending;
        color_ = slot.color;
        depth_ = slot.depth;
        width_ = slot.width;
        height_ = slot.height;
        color_format_ = slot.color_format;
        depth_format_ = slot.depth_format;
    }
    bool wait_pending() {
        if (!pending_) return true;
        pending_ = false;
        HOST_CHECK(vkWaitForFences(device_, 1, &fence_, VK_TRUE, UINT64_MAX));
        HOST_CHECK(vkResetFences(device_, 1, &fence_));
        return true;
    }

};

bool VulkanHost::initialize() {
    OwnCalls own(*this);
    uint32_t layer_count = 0;
    HOST_CHECK(vkEnumerateInstanceLayerProperties(&layer_count, nullptr));
    std::vector<VkLayerProperties> layers(layer_count);
    HOST_CHECK(vkEnumerateInstanceLayerProperties(&layer_count, layers.data()));
    bool has_validation = false;
    for (const VkLayerProperties& layer : layers)
        if (std::strcmp(layer.layerName, "VK_LAYER_KHRONOS_validation") == 0) has_validation = true;
    if (!has_validation)
        return fail("VK_LAYER_KHRONOS_validation is not installed (Debian: vulkan-validationlayers); the Vulkan host "
                    "refuses to run without it because tests must see every validation message");

    // Warnings and errors of every type are counted: validation (spec violations), general
    // (loader and layer problems) and performance (the default layer settings emit none of
    // these as spam). Info and verbose messages are not problems and are ignored.
    VkDebugUtilsMessengerCreateInfoEXT messenger_info = {VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messenger_info.messageSeverity =
        VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messenger_info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messenger_info.pfnUserCallback = &VulkanHost::on_message;
    messenger_info.pUserData = this;

    VkApplicationInfo app = {VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "opal-vulkan-host";
    app.apiVersion = VK_API_VERSION_1_3;
    const char* layer_names[] = {"VK_LAYER_KHRONOS_validation"};
    const char* extensions[] = {VK_EXT_DEBUG_UTILS_EXTENSION_NAME};
    // Synchronisation validation on top of the default checks: missing or wrong barriers are
    // the Vulkan bugs that pass on one driver and corrupt images on another.
    // Best practices too: Opal's calls must raise no warning of any kind (the few the host's own
    // calls raise by design are listed in kAcceptedHostWarnings).
    const VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT,
                                                    VK_VALIDATION_FEATURE_ENABLE_BEST_PRACTICES_EXT};
    VkValidationFeaturesEXT validation_features = {VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    validation_features.pNext = &messenger_info;  // the messenger also catches vkCreateInstance's messages
    validation_features.enabledValidationFeatureCount = uint32_t(sizeof(enables) / sizeof(enables[0]));
    validation_features.pEnabledValidationFeatures = enables;
    VkInstanceCreateInfo instance_info = {VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    instance_info.pNext = &validation_features;
    instance_info.pApplicationInfo = &app;
    instance_info.enabledLayerCount = 1;
    instance_info.ppEnabledLayerNames = layer_names;
    instance_info.enabledExtensionCount = 1;
    instance_info.ppEnabledExtensionNames = extensions;
    HOST_CHECK(vkCreateInstance(&instance_info, nullptr, &instance_));
    auto create_messenger = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
    if (!create_messenger) return fail("vkCreateDebugUtilsMessengerEXT is missing");
    HOST_CHECK(create_messenger(instance_, &messenger_info, nullptr, &messenger_));

    if (!pick_physical_device()) return false;
    vkGetPhysicalDeviceMemoryProperties(physical_device_, &memory_properties_);

    const float priority = 1.0f;
    VkDeviceQueueCreateInfo queue_info = {VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    queue_info.queueFamilyIndex = queue_family_;
    queue_info.queueCount = 1;
    queue_info.pQueuePriorities = &priority;
    VkPhysicalDeviceVulkan13Features features13 = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    features13.dynamicRendering = VK_TRUE;
    // Every 1.3 device supports maintenance4. It must be enabled because the build compiles
    // SPIR-V 1.6, where compute shaders declare their workgroup size with LocalSizeId.
    features13.maintenance4 = VK_TRUE;
    const char* device_extensions[] = {VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME};
    VkDeviceCreateInfo device_info = {VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    device_info.pNext = &features13;
    device_info.queueCreateInfoCount = 1;
    device_info.pQueueCreateInfos = &queue_info;
    device_info.enabledExtensionCount = 1;
    device_info.ppEnabledExtensionNames = device_extensions;
    HOST_CHECK(vkCreateDevice(physical_device_, &device_info, nullptr, &device_));
    vkGetDeviceQueue(device_, queue_family_, 0, &queue_);

    if (!create_commands(&pool_, &commands_)) return false;
    VkFenceCreateInfo fence_info = {VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    HOST_CHECK(vkCreateFence(device_, &fence_info, nullptr, &fence_));
    slots_.resize(1);
    store_slot(slots_[0]);
    return true;
}

bool VulkanHost::set_slot_count(uint32_t count) {
    if (frame_open_ || count == 0 || count > kMaxSlots) return fail("set_slot_count: 1..3 slots, outside a frame");
    if (count < slot_count()) return fail("set_slot_count: slots are only added");
    store_slot(slots_[current_slot_]);
    while (slots_.size() < count) {
        Slot slot;
        if (!create_commands(&slot.pool, &slot.commands)) return false;
        VkFenceCreateInfo fence_info = {VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        HOST_CHECK(vkCreateFence(device_, &fence_info, nullptr, &slot.fence));
        slots_.push_back(slot);
    }
    return true;
}

bool VulkanHost::create_commands(VkCommandPool* pool, VkCommandBuffer* commands) {
    // One pool per command buffer, reset whole before each recording (as engines do per frame).
    VkCommandPoolCreateInfo pool_info = {VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pool_info.queueFamilyIndex = queue_family_;
    HOST_CHECK(vkCreateCommandPool(device_, &pool_info, nullptr, pool));
    VkCommandBufferAllocateInfo allocate_info = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    allocate_info.commandPool = *pool;
    allocate_info.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    allocate_info.commandBufferCount = 1;
    HOST_CHECK(vkAllocateCommandBuffers(device_, &allocate_info, commands));
    return true;
}

bool VulkanHost::select_slot(uint32_t slot) {
    if (frame_open_ || slot >= slot_count()) return fail("select_slot: no such slot, or a frame is open");
    store_slot(slots_[current_slot_]);
    current_slot_ = slot;
    load_slot(slots_[slot]);
    return wait_pending();
}

bool VulkanHost::pick_physical_device() {
    uint32_t count = 0;
    HOST_CHECK(vkEnumeratePhysicalDevices(instance_, &count, nullptr));
    std::vector<VkPhysicalDevice> devices(count);
    HOST_CHECK(vkEnumeratePhysicalDevices(instance_, &count, devices.data()));
    const char* wanted = std::getenv("OPAL_VULKAN_DEVICE");
    const bool want_cpu = wanted && std::strcmp(wanted, "cpu") == 0;
    const bool want_gpu = wanted && std::strcmp(wanted, "gpu") == 0;
    if (wanted && !want_cpu && !want_gpu) return fail(std::string("OPAL_VULKAN_DEVICE is \"") + wanted + "\"; use cpu or gpu");
    int best_score = -1;
    std::string rejected;
    for (VkPhysicalDevice candidate : devices) {
        VkPhysicalDeviceProperties properties;
        vkGetPhysicalDeviceProperties(candidate, &properties);
        const bool cpu = properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU;
        if ((want_cpu && !cpu) || (want_gpu && cpu)) continue;
        VkPhysicalDeviceVulkan13Features features13 = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
        VkPhysicalDeviceFeatures2 features = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
        features.pNext = &features13;
        vkGetPhysicalDeviceFeatures2(candidate, &features);
        uint32_t extension_count = 0;
        vkEnumerateDeviceExtensionProperties(candidate, nullptr, &extension_count, nullptr);
        std::vector<VkExtensionProperties> extensions(extension_count);
        vkEnumerateDeviceExtensionProperties(candidate, nullptr, &extension_count, extensions.data());
        bool push_descriptor = false;
        for (const VkExtensionProperties& extension : extensions)
            if (std::strcmp(extension.extensionName, VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME) == 0) push_descriptor = true;
        uint32_t family_count = 0;
        vkGetPhysicalDeviceQueueFamilyProperties(candidate, &family_count, nullptr);
        std::vector<VkQueueFamilyProperties> families(family_count);
        vkGetPhysicalDeviceQueueFamilyProperties(candidate, &family_count, families.data());
        uint32_t family = UINT32_MAX;
        for (uint32_t i = 0; i < family_count && family == UINT32_MAX; ++i)
            if ((families[i].queueFlags & (VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT)) ==
                (VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT))
                family = i;
        if (properties.apiVersion < VK_API_VERSION_1_3 || !features13.dynamicRendering || !features13.maintenance4 ||
            !push_descriptor || family == UINT32_MAX) {
            rejected += std::string(" ") + properties.deviceName +
                        " (needs 1.3, dynamicRendering, maintenance4, push descriptors, a graphics+compute queue);";
            continue;
        }
        const int score = properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU     ? 4
                          : properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU ? 3
                          : properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU    ? 2
                                                                                            : 1;
        if (score > best_score) {
            best_score = score;
            physical_device_ = candidate;
            properties_ = properties;
            queue_family_ = family;
        }
    }
    if (!physical_device_)
        return fail("no usable Vulkan device" + std::string(wanted ? " of the kind OPAL_VULKAN_DEVICE asks for" : "") +
                    ":" + (rejected.empty() ? std::string(" none found") : rejected));
    return true;
}

uint32_t VulkanHost::memory_type(uint32_t bits, VkMemoryPropertyFlags flags) const {
    for (uint32_t i = 0; i < memory_properties_.memoryTypeCount; ++i)
        if ((bits & (1u << i)) && (memory_properties_.memoryTypes[i].propertyFlags & flags) == flags) return i;
    return UINT32_MAX;
}

bool VulkanHost::create_image(uint32_t width, uint32_t height, VkFormat format, bool depth, Image* out) {
    OwnCalls own(*this);
    out->format = format;
    out->layout = VK_IMAGE_LAYOUT_UNDEFINED;
    out->aspects = !depth ? VK_IMAGE_ASPECT_COLOR_BIT
                   : format == VK_FORMAT_D32_SFLOAT ? VK_IMAGE_ASPECT_DEPTH_BIT
                                                    : VK_IMAGE_ASPECT_DEPTH_BIT | VK_IMAGE_ASPECT_STENCIL_BIT;
    VkImageCreateInfo info = {VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    info.imageType = VK_IMAGE_TYPE_2D;
    info.format = format;
    info.extent = {width, height, 1};
    info.mipLevels = 1;
    info.arrayLayers = 1;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.tiling = VK_IMAGE_TILING_OPTIMAL;
    info.usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT |
                 (depth ? VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT : VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT);
    info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    HOST_CHECK(vkCreateImage(device_, &info, nullptr, &out->image));
    VkMemoryRequirements requirements;
    vkGetImageMemoryRequirements(device_, out->image, &requirements);
    uint32_t type = memory_type(requirements.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    if (type == UINT32_MAX) type = memory_type(requirements.memoryTypeBits, 0);
    VkMemoryAllocateInfo allocate = {VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, nullptr, requirements.size, type};
    HOST_CHECK(vkAllocateMemory(device_, &allocate, nullptr, &out->memory));
    HOST_CHECK(vkBindImageMemory(device_, out->image, out->memory, 0));
    // The view shows the depth aspect only: Opal attaches and samples it, and Vulkan samples
    // one aspect of a depth/stencil image at a time.
    VkImageViewCreateInfo view = {VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    view.image = out->image;
    view.viewType = VK_IMAGE_VIEW_TYPE_2D;
    view.format = format;
    view.subresourceRange = {depth ? VkImageAspectFlags(VK_IMAGE_ASPECT_DEPTH_BIT) : VkImageAspectFlags(VK_IMAGE_ASPECT_COLOR_BIT),
                             0, 1, 0, 1};
    HOST_CHECK(vkCreateImageView(device_, &view, nullptr, &out->view));
    return true;
}

void VulkanHost::destroy_image(Image* image) {
    if (image->view) vkDestroyImageView(device_, image->view, nullptr);
    if (image->image) vkDestroyImage(device_, image->image, nullptr);
    if (image->memory) vkFreeMemory(device_, image->memory, nullptr);
    *image = Image{};
}

void VulkanHost::destroy() {
    if (device_) {
        vkDeviceWaitIdle(device_);
        if (!slots_.empty()) {
            store_slot(slots_[current_slot_]);
            for (Slot& slot : slots_) {
                destroy_image(&slot.color);
                destroy_image(&slot.depth);
                if (slot.fence) vkDestroyFence(device_, slot.fence, nullptr);
                if (slot.pool) vkDestroyCommandPool(device_, slot.pool, nullptr);  // frees its command buffer
            }
            slots_.clear();
            color_ = depth_ = Image{};
            fence_ = VK_NULL_HANDLE;
            pool_ = VK_NULL_HANDLE;
        }
        destroy_targets();
        for (GeometryBuffer& buffer : geometry_) {
            vkDestroyBuffer(device_, buffer.buffer, nullptr);
            vkFreeMemory(device_, buffer.memory, nullptr);
        }
        geometry_.clear();
        for (Image& texture : textures_) destroy_image(&texture);
        textures_.clear();
        if (fence_) vkDestroyFence(device_, fence_, nullptr);
        if (pool_) vkDestroyCommandPool(device_, pool_, nullptr);
        vkDestroyDevice(device_, nullptr);
        device_ = VK_NULL_HANDLE;
    }
    if (messenger_) {
        auto destroy_messenger = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
        if (destroy_messenger) destroy_messenger(instance_, messenger_, nullptr);
        messenger_ = VK_NULL_HANDLE;
    }
    if (instance_) vkDestroyInstance(instance_, nullptr);
    instance_ = VK_NULL_HANDLE;
}

bool VulkanHost::create_targets(uint32_t width, uint32_t height, ColorFormat color, DepthFormat depth) {
    if (frame_open_) return fail("create_targets during a frame");
    if (width == 0 || height == 0) return fail("create_targets: zero size");
    if (!wait_pending()) return false;  // the slot's last frame used its targets
    destroy_targets();
    const VkFormat color_format = color == ColorFormat::RGBA8     ? VK_FORMAT_R8G8B8A8_UNORM
                                  : color == ColorFormat::RGBA16F ? VK_FORMAT_R16G16B16A16_SFLOAT
                                                                  : VK_FORMAT_R32G32B32A32_SFLOAT;
    const VkFormat depth_format = depth == DepthFormat::Depth32F ? VK_FORMAT_D32_SFLOAT : VK_FORMAT_D24_UNORM_S8_UINT;
    if (!create_image(width, height, color_format, false, &color_) || !create_image(width, height, depth_format, true, &depth_))
        return false;
    width_ = width;
    height_ = height;
    color_format_ = color;
    depth_format_ = depth;
    const float black[4] = {0, 0, 0, 0};
    return clear_targets(black, 1.0f);
}

bool VulkanHost::begin_commands() {
    if (!wait_pending()) return false;
    HOST_CHECK(vkResetCommandPool(device_, pool_, 0));
    VkCommandBufferBeginInfo begin = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    HOST_CHECK(vkBeginCommandBuffer(commands_, &begin));
    return true;
}

bool VulkanHost::submit_commands() {
    HOST_CHECK(vkEndCommandBuffer(commands_));
    VkSubmitInfo submit = {VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &commands_;
    HOST_CHECK(vkQueueSubmit(queue_, 1, &submit, fence_));
    HOST_CHECK(vkWaitForFences(device_, 1, &fence_, VK_TRUE, UINT64_MAX));
    HOST_CHECK(vkResetFences(device_, 1, &fence_));
    return true;
}

void VulkanHost::transition(Image& image, VkImageLayout next) {
    // Same layout: the host's next use is the kind of its last (a copy after Opal left the image
    // in TRANSFER_SRC_OPTIMAL with a barrier to transfer reads, or a second read-back).
    if (image.layout == next) return;
    // From the host's last use of the image (which its layout stands for) to the next.
    const Scope last = host_scope(image.layout), following = host_scope(next);
    constexpr VkAccessFlags kWrites =
        VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    VkImageMemoryBarrier barrier = {VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
    barrier.srcAccessMask = last.access & kWrites;
    barrier.dstAccessMask = following.access;
    barrier.oldLayout = image.layout;
    barrier.newLayout = next;
    barrier.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.image = image.image;
    barrier.subresourceRange = {image.aspects, 0, 1, 0, 1};
    vkCmdPipelineBarrier(commands_, last.stages, following.stages, 0, 0, nullptr, 0, nullptr, 1, &barrier);
    image.layout = next;
}

bool VulkanHost::clear_targets(const float color[4], float depth) {
    if (frame_open_ || !color_.image) return fail("clear_targets needs targets and no open frame");
    if (!begin_commands()) return false;
    transition(color_, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
    transition(depth_, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
    VkClearColorValue clear_color;
    std::memcpy(clear_color.float32, color, sizeof(clear_color.float32));
    VkImageSubresourceRange color_range = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    vkCmdClearColorImage(commands_, color_.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &clear_color, 1, &color_range);
    VkClearDepthStencilValue clear_depth = {depth, 0};
    VkImageSubresourceRange depth_range = {depth_.aspects, 0, 1, 0, 1};
    vkCmdClearDepthStencilImage(commands_, depth_.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &clear_depth, 1, &depth_range);
    // Where an engine keeps its targets between passes.
    transition(color_, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
    transition(depth_, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL);
    return submit_commands();
}

constexpr VkBufferUsageFlags kStagingUsage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;

bool VulkanHost::create_buffer(VkDeviceSize size, VkBufferUsageFlags usage, VkBuffer* buffer, VkDeviceMemory* memory,
                               void** mapped) {
    OwnCalls own(*this);
    VkBufferCreateInfo info = {VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = size;
    info.usage = usage;
    HOST_CHECK(vkCreateBuffer(device_, &info, nullptr, buffer));
    VkMemoryRequirements requirements;
    vkGetBufferMemoryRequirements(device_, *buffer, &requirements);
    const uint32_t type = memory_type(requirements.memoryTypeBits,
                                      VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    if (type == UINT32_MAX) return fail("no host-visible coherent memory for a staging buffer");
    VkMemoryAllocateInfo allocate = {VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, nullptr, requirements.size, type};
    HOST_CHECK(vkAllocateMemory(device_, &allocate, nullptr, memory));
    HOST_CHECK(vkBindBufferMemory(device_, *buffer, *memory, 0));
    HOST_CHECK(vkMapMemory(device_, *memory, 0, VK_WHOLE_SIZE, 0, mapped));
    return true;
}

HostTexture VulkanHost::create_texture_3d(uint32_t width, uint32_t height, uint32_t depth, VolumeFormat format,
                                          const float* texels, bool flat) {
    OwnCalls own(*this);
    HostTexture result;
    if (width == 0 || height == 0 || depth == 0 || (flat && depth != 1) || !texels || frame_open_) {
        fail("create_texture_3d: zero size, a flat texture with depth > 1, no texels, or an open frame");
        return result;
    }
    VkFormat vk_format = VK_FORMAT_R32G32B32A32_SFLOAT;
    switch (format) {
        case VolumeFormat::R16F: vk_format = VK_FORMAT_R16_SFLOAT; break;
        case VolumeFormat::R32F: vk_format = VK_FORMAT_R32_SFLOAT; break;
        case VolumeFormat::RGBA16F: vk_format = VK_FORMAT_R16G16B16A16_SFLOAT; break;
        case VolumeFormat::RGBA32F: break;
        case VolumeFormat::R32UI: vk_format = VK_FORMAT_R32_UINT; break;
    }
    const std::vector<unsigned char> bytes = volume_texel_bytes(format, texels, size_t(width) * height * depth);
    Image image;
    image.format = vk_format;
    image.aspects = VK_IMAGE_ASPECT_COLOR_BIT;
    VkImageCreateInfo info = {VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    info.imageType = flat ? VK_IMAGE_TYPE_2D : VK_IMAGE_TYPE_3D;
    info.format = vk_format;
    info.extent = {width, height, depth};
    info.mipLevels = 1;
    info.arrayLayers = 1;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.tiling = VK_IMAGE_TILING_OPTIMAL;
    info.usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    VkBuffer staging = VK_NULL_HANDLE;
    VkDeviceMemory staging_memory = VK_NULL_HANDLE;
    void* mapped = nullptr;
    bool ok = false;
    do {
        VkResult vr = vkCreateImage(device_, &info, nullptr, &image.image);
        if (vr != VK_SUCCESS) { fail("vkCreateImage (create_texture_3d) failed", vr); break; }
        VkMemoryRequirements requirements;
        vkGetImageMemoryRequirements(device_, image.image, &requirements);
        uint32_t type = memory_type(requirements.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
        if (type == UINT32_MAX) type = memory_type(requirements.memoryTypeBits, 0);
        VkMemoryAllocateInfo allocate = {VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, nullptr, requirements.size, type};
        vr = vkAllocateMemory(device_, &allocate, nullptr, &image.memory);
        if (vr != VK_SUCCESS) { fail("vkAllocateMemory (create_texture_3d) failed", vr); break; }
        vr = vkBindImageMemory(device_, image.image, image.memory, 0);
        if (vr != VK_SUCCESS) { fail("vkBindImageMemory (create_texture_3d) failed", vr); break; }
        VkImageViewCreateInfo view = {VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        view.image = image.image;
        view.viewType = flat ? VK_IMAGE_VIEW_TYPE_2D : VK_IMAGE_VIEW_TYPE_3D;
        view.format = vk_format;
        view.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        vr = vkCreateImageView(device_, &view, nullptr, &image.view);
        if (vr != VK_SUCCESS) { fail("vkCreateImageView (create_texture_3d) failed", vr); break; }
        if (!create_buffer(VkDeviceSize(bytes.size()), kStagingUsage, &staging, &staging_memory, &mapped)) break;
        std::memcpy(mapped, bytes.data(), bytes.size());
        if (!begin_commands()) break;
        transition(image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
        VkBufferImageCopy region = {};
        region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.imageExtent = {width, height, depth};
        vkCmdCopyBufferToImage(commands_, staging, image.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
        transition(image, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
        ok = submit_commands();
    } while (false);
    if (staging) vkDestroyBuffer(device_, staging, nullptr);
    if (staging_memory) vkFreeMemory(device_, staging_memory, nullptr);
    if (!ok) {
        destroy_image(&image);
        return result;
    }
    textures_.push_back(image);
    result.vk_image = uint64_t(reinterpret_cast<uintptr_t>(image.image));
    result.vk_image_view = uint64_t(reinterpret_cast<uintptr_t>(image.view));
    result.vk_format = int32_t(vk_format);
    result.vk_layout = int32_t(VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    result.width = width;
    result.height = height;
    result.depth = depth;
    return result;
}

bool VulkanHost::write_depth(const std::vector<float>& depth) {
    if (frame_open_ || !depth_.image) return fail("write_depth needs targets and no open frame");
    if (depth.size() != size_t(width_) * height_) return fail("write_depth: wrong number of values");
    VkBuffer buffer;
    VkDeviceMemory memory;
    void* mapped;
    if (!create_buffer(VkDeviceSize(depth.size()) * 4, kStagingUsage, &buffer, &memory, &mapped)) return false;
    auto* words = static_cast<uint32_t*>(mapped);
    for (size_t i = 0; i < depth.size(); ++i) {
        if (depth_format_ == DepthFormat::Depth32F) {
            std::memcpy(&words[i], &depth[i], 4);
        } else {
            // The depth aspect of D24_UNORM_S8_UINT copies as 24-bit unorm in the low bits of 32.
            const float clamped = depth[i] < 0 ? 0 : depth[i] > 1 ? 1 : depth[i];
            words[i] = uint32_t(std::lround(double(clamped) * 16777215.0));
        }
    }
    bool ok = begin_commands();
    if (ok) {
        transition(depth_, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
        VkBufferImageCopy region = {};
        region.imageSubresource = {VK_IMAGE_ASPECT_DEPTH_BIT, 0, 0, 1};
        region.imageExtent = {width_, height_, 1};
        vkCmdCopyBufferToImage(commands_, buffer, depth_.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
        transition(depth_, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL);
        ok = submit_commands();
    }
    vkDestroyBuffer(device_, buffer, nullptr);
    vkFreeMemory(device_, memory, nullptr);
    return ok;
}

const void* VulkanHost::begin_frame() {
    if (frame_open_ || !color_.image) {
        fail("begin_frame needs targets and no open frame");
        return nullptr;
    }
    if (!begin_commands()) return nullptr;
    frame_open_ = true;
    targets_ = {};
    targets_.header.type = OPAL_STRUCTURE_TYPE_VULKAN_FRAME_TARGETS;
    targets_.header.size = sizeof(targets_);
    targets_.command_buffer = commands_;
    targets_.frame_index = ++frame_counter_;
    // The host reads both targets back next, so it asks for transfer-source layouts.
    targets_.color = describe_image(color_, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, width_, height_);
    targets_.depth = describe_image(depth_, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, width_, height_);
    return &targets_;
}

const void* VulkanHost::other_slot_targets(uint32_t slot) {
    if (!frame_open_ || slot >= slot_count() || slot == current_slot_) {
        fail("other_slot_targets: needs an open frame and another slot");
        return nullptr;
    }
    const Slot& other = slots_[slot];
    if (!other.color.image || other.pending || other.color.layout == VK_IMAGE_LAYOUT_UNDEFINED ||
        other.depth.layout == VK_IMAGE_LAYOUT_UNDEFINED) {
        fail("other_slot_targets: the slot has no cleared targets, or its frame is still executing");
        return nullptr;
    }
    other_targets_ = {};
    other_targets_.header.type = OPAL_STRUCTURE_TYPE_VULKAN_FRAME_TARGETS;
    other_targets_.header.size = sizeof(other_targets_);
    other_targets_.command_buffer = commands_;
    other_targets_.frame_index = targets_.frame_index;
    other_targets_.color = describe_image(other.color, other.color.layout, other.width, other.height);
    other_targets_.depth = describe_image(other.depth, other.depth.layout, other.width, other.height);
    return &other_targets_;
}

bool VulkanHost::end_frame() {
    if (!frame_open_) return fail("end_frame without begin_frame");
    frame_open_ = false;
    if (!submit_commands()) return false;
    color_.layout = targets_.color.layout_after;
    depth_.layout = targets_.depth.layout_after;
    return true;
}

bool VulkanHost::end_frame_async() {
    if (!frame_open_) return fail("end_frame_async without begin_frame");
    frame_open_ = false;
    HOST_CHECK(vkEndCommandBuffer(commands_));
    VkSubmitInfo submit = {VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &commands_;
    HOST_CHECK(vkQueueSubmit(queue_, 1, &submit, fence_));
    pending_ = true;
    color_.layout = targets_.color.layout_after;
    depth_.layout = targets_.depth.layout_after;
    return true;
}

bool VulkanHost::read_image(Image& image, VkImageAspectFlags aspect, uint32_t texel_bytes,
                            std::vector<unsigned char>* bytes) {
    if (frame_open_ || !image.image) return fail("read-back needs targets and no open frame");
    const VkDeviceSize size = VkDeviceSize(width_) * height_ * texel_bytes;
    VkBuffer buffer;
    VkDeviceMemory memory;
    void* mapped;
    if (!create_buffer(size, kStagingUsage, &buffer, &memory, &mapped)) return false;
    bool ok = begin_commands();
    if (ok) {
        const VkImageLayout previous = image.layout;
        transition(image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
        VkBufferImageCopy region = {};
        region.imageSubresource = {aspect, 0, 0, 1};
        region.imageExtent = {width_, height_, 1};
        vkCmdCopyImageToBuffer(commands_, image.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buffer, 1, &region);
        // A fence makes nothing visible to the host: the copy's writes need a barrier to host reads.
        VkMemoryBarrier to_host = {VK_STRUCTURE_TYPE_MEMORY_BARRIER};
        to_host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        to_host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
        vkCmdPipelineBarrier(commands_, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &to_host, 0,
                             nullptr, 0, nullptr);
        if (previous != VK_IMAGE_LAYOUT_UNDEFINED) transition(image, previous);
        ok = submit_commands();
    }
    if (ok) bytes->assign(static_cast<unsigned char*>(mapped), static_cast<unsigned char*>(mapped) + size);
    vkDestroyBuffer(device_, buffer, nullptr);
    vkFreeMemory(device_, memory, nullptr);
    return ok;
}

bool VulkanHost::read_color(std::vector<float>* rgba) {
    const uint32_t texel = color_format_ == ColorFormat::RGBA8 ? 4 : color_format_ == ColorFormat::RGBA16F ? 8 : 16;
    std::vector<unsigned char> bytes;
    if (!read_image(color_, VK_IMAGE_ASPECT_COLOR_BIT, texel, &bytes)) return false;
    const size_t values = size_t(width_) * height_ * 4;
    rgba->resize(values);
    for (size_t i = 0; i < values; ++i) {
        if (color_format_ == ColorFormat::RGBA8) {
            (*rgba)[i] = float(bytes[i]) / 255.0f;
        } else if (color_format_ == ColorFormat::RGBA16F) {
            uint16_t half;
            std::memcpy(&half, &bytes[2 * i], 2);
            (*rgba)[i] = tools::half_to_float(half);
        } else {
            std::memcpy(&(*rgba)[i], &bytes[4 * i], 4);
        }
    }
    return true;
}

bool VulkanHost::read_depth(std::vector<float>* depth) {
    std::vector<unsigned char> bytes;
    if (!read_image(depth_, VK_IMAGE_ASPECT_DEPTH_BIT, 4, &bytes)) return false;
    const size_t count = size_t(width_) * height_;
    depth->resize(count);
    for (size_t i = 0; i < count; ++i) {
        uint32_t word;
        std::memcpy(&word, &bytes[4 * i], 4);
        if (depth_format_ == DepthFormat::Depth32F) std::memcpy(&(*depth)[i], &word, 4);
        else (*depth)[i] = float(word & 0xFFFFFFu) / 16777215.0f;  // the top byte is undefined
    }
    return true;
}

}  // namespace

bool vulkan_host_backend_desc(Host& host, opal_vulkan_backend_desc* desc) {
    auto* vulkan = dynamic_cast<VulkanHost*>(&host);
    if (!vulkan) return false;
    *desc = {};
    desc->header.type = OPAL_STRUCTURE_TYPE_VULKAN_BACKEND_DESC;
    desc->header.size = sizeof(*desc);
    vulkan->fill_backend_desc(desc);
    return true;
}

std::unique_ptr<Host> create_vulkan_host(std::string* error) {
    auto host = std::make_unique<VulkanHost>();
    if (!host->initialize()) {
        if (error) *error = "Vulkan host: " + host->error();
        return nullptr;
    }
    return host;
}

}  // namespace opal::hosts
