// Every public function called with bad input: NULLs, wrong struct type and size, unknown
// chained structs, out-of-range enums and booleans, NaN/inf, stale handles. Each must return
// an error with a message naming the argument, never crash, and leave outputs NULL.
#include <opal/opal.h>
#include <opal/opal_gl.h>
#include <opal/opal_vulkan.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

namespace {

class BadInput : public ::testing::Test {
protected:
    void SetUp() override {
        opal_context_desc desc;
        ASSERT_EQ(opal_context_desc_defaults(&desc), OPAL_OK);
        ASSERT_EQ(opal_context_create(&desc, &context_), OPAL_OK);
        opal_null_backend_desc null_desc;
        opal_null_backend_desc_defaults(&null_desc);
        ASSERT_EQ(opal_backend_create_null(context_, &null_desc, &backend_), OPAL_OK);
        opal_frame_desc_defaults(&frame_);
        opal_test_scene_desc_defaults(&scene_);
    }
    void TearDown() override {
        EXPECT_EQ(opal_backend_destroy(backend_), OPAL_OK);
        EXPECT_EQ(opal_context_destroy(context_), OPAL_OK);
    }

    // Asserts `result` is INVALID_ARGUMENT with `id` and a message mentioning `argument`.
    static void expect_rejected(opal_result result, uint32_t id, const char* argument) {
        EXPECT_EQ(result, OPAL_ERROR_INVALID_ARGUMENT) << argument;
        EXPECT_EQ(opal_get_last_message_id(), id) << argument << ": " << opal_get_last_error_message();
        EXPECT_NE(std::strstr(opal_get_last_error_message(), argument), nullptr)
            << "message \"" << opal_get_last_error_message() << "\" does not name " << argument;
    }

    opal_result render() { return opal_test_scene_render(backend_, &frame_, &scene_); }

    opal_context context_ = nullptr;
    opal_backend backend_ = nullptr;
    opal_frame_desc frame_;
    opal_test_scene_desc scene_;
};

TEST_F(BadInput, DefaultsFunctionsRejectNull) {
    expect_rejected(opal_context_desc_defaults(nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    expect_rejected(opal_null_backend_desc_defaults(nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    expect_rejected(opal_gl_backend_desc_defaults(nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    expect_rejected(opal_vulkan_backend_desc_defaults(nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    expect_rejected(opal_frame_desc_defaults(nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    expect_rejected(opal_test_scene_desc_defaults(nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
}

TEST_F(BadInput, ContextCreate) {
    opal_context out = nullptr;
    expect_rejected(opal_context_create(nullptr, &out), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    opal_context_desc desc;
    opal_context_desc_defaults(&desc);
    expect_rejected(opal_context_create(&desc, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "out");
    desc.header.type = OPAL_STRUCTURE_TYPE_FRAME_DESC;
    expect_rejected(opal_context_create(&desc, &out), OPAL_MESSAGE_WRONG_STRUCT_TYPE, "desc->header.type");
    opal_context_desc_defaults(&desc);
    desc.header.size = 4;
    expect_rejected(opal_context_create(&desc, &out), OPAL_MESSAGE_WRONG_STRUCT_SIZE, "desc->header.size");
    opal_context_desc_defaults(&desc);
    desc.log_min_severity = 4;
    expect_rejected(opal_context_create(&desc, &out), OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "desc->log_min_severity");
    opal_context_desc_defaults(&desc);
    opal_struct_header unknown = {999, sizeof(opal_struct_header), nullptr};
    desc.header.next = &unknown;
    expect_rejected(opal_context_create(&desc, &out), OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT, "desc->header.next");
    EXPECT_EQ(out, nullptr);
}

TEST_F(BadInput, ContextAndBackendHandles) {
    expect_rejected(opal_context_destroy(nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "context");
    int not_a_context = 0;
    expect_rejected(opal_context_destroy(reinterpret_cast<opal_context>(&not_a_context)), OPAL_MESSAGE_INVALID_HANDLE,
                    "context");
    expect_rejected(opal_backend_destroy(nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "backend");
    // A context handle passed where a backend is expected is not a live backend.
    expect_rejected(opal_backend_destroy(reinterpret_cast<opal_backend>(context_)), OPAL_MESSAGE_INVALID_HANDLE, "backend");
    opal_backend_info info;
    info.header = {OPAL_STRUCTURE_TYPE_BACKEND_INFO, sizeof(info), nullptr};
    expect_rejected(opal_backend_get_info(nullptr, &info), OPAL_MESSAGE_NULL_ARGUMENT, "backend");
    expect_rejected(opal_backend_get_info(backend_, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "info");
    info.header.type = OPAL_STRUCTURE_TYPE_MEMORY_USAGE;
    expect_rejected(opal_backend_get_info(backend_, &info), OPAL_MESSAGE_WRONG_STRUCT_TYPE, "info->header.type");
    opal_memory_usage usage;
    usage.header = {OPAL_STRUCTURE_TYPE_MEMORY_USAGE, 8, nullptr};
    expect_rejected(opal_backend_get_memory_usage(backend_, &usage), OPAL_MESSAGE_WRONG_STRUCT_SIZE, "usage->header.size");
    expect_rejected(opal_backend_get_memory_usage(backend_, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "usage");
}

TEST_F(BadInput, BackendCreation) {
    opal_backend out = reinterpret_cast<opal_backend>(0x1);
    opal_null_backend_desc null_desc;
    opal_null_backend_desc_defaults(&null_desc);
    expect_rejected(opal_backend_create_null(nullptr, &null_desc, &out), OPAL_MESSAGE_NULL_ARGUMENT, "context");
    EXPECT_EQ(out, nullptr);
    expect_rejected(opal_backend_create_null(context_, nullptr, &out), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    expect_rejected(opal_backend_create_null(context_, &null_desc, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "out");
    null_desc.reserved[1] = 1;
    expect_rejected(opal_backend_create_null(context_, &null_desc, &out), OPAL_MESSAGE_RESERVED_NOT_ZERO, "desc->reserved");

    opal_gl_backend_desc gl;
    opal_gl_backend_desc_defaults(&gl);
    expect_rejected(opal_backend_create_gl(context_, &gl, &out), OPAL_MESSAGE_NULL_ARGUMENT, "desc->get_proc_address");
    gl.get_proc_address = [](const char*, void*) -> void* { return nullptr; };
    gl.reserved = 1;
    expect_rejected(opal_backend_create_gl(context_, &gl, &out), OPAL_MESSAGE_RESERVED_NOT_ZERO, "desc->reserved");
    gl.reserved = 0;
    gl.header.type = OPAL_STRUCTURE_TYPE_VULKAN_BACKEND_DESC;
    expect_rejected(opal_backend_create_gl(context_, &gl, &out), OPAL_MESSAGE_WRONG_STRUCT_TYPE, "desc->header.type");

    opal_vulkan_backend_desc vk;
    opal_vulkan_backend_desc_defaults(&vk);
    expect_rejected(opal_backend_create_vulkan(context_, &vk, &out), OPAL_MESSAGE_NULL_ARGUMENT, "desc->instance");
    vk.header.size = 12;
    expect_rejected(opal_backend_create_vulkan(context_, &vk, &out), OPAL_MESSAGE_WRONG_STRUCT_SIZE, "desc->header.size");
    // Handles that are never used: the desc is refused before any Vulkan call.
    opal_vulkan_backend_desc_defaults(&vk);
    vk.instance = reinterpret_cast<VkInstance>(uintptr_t(0x10));
    vk.physical_device = reinterpret_cast<VkPhysicalDevice>(uintptr_t(0x20));
    vk.device = reinterpret_cast<VkDevice>(uintptr_t(0x30));
    vk.queue = reinterpret_cast<VkQueue>(uintptr_t(0x40));
    vk.get_instance_proc_addr = [](VkInstance, const char*) -> PFN_vkVoidFunction { return nullptr; };
    vk.frames_in_flight = 17;
    expect_rejected(opal_backend_create_vulkan(context_, &vk, &out), OPAL_MESSAGE_FRAMES_IN_FLIGHT_RANGE,
                    "desc->frames_in_flight");
    EXPECT_EQ(out, nullptr);
}

TEST_F(BadInput, FrameDesc) {
    ASSERT_EQ(render(), OPAL_OK);
    expect_rejected(opal_test_scene_render(backend_, nullptr, &scene_), OPAL_MESSAGE_NULL_ARGUMENT, "frame");
    frame_.header.type = OPAL_STRUCTURE_TYPE_TEST_SCENE_DESC;
    expect_rejected(render(), OPAL_MESSAGE_WRONG_STRUCT_TYPE, "frame->header.type");
    opal_frame_desc_defaults(&frame_);
    frame_.projection[5] = NAN;
    expect_rejected(render(), OPAL_MESSAGE_NOT_FINITE, "frame->projection");
    opal_frame_desc_defaults(&frame_);
    frame_.view[12] = INFINITY;
    expect_rejected(render(), OPAL_MESSAGE_NOT_FINITE, "frame->view");
    opal_frame_desc_defaults(&frame_);
    frame_.near_plane = NAN;
    expect_rejected(render(), OPAL_MESSAGE_NOT_FINITE, "frame->near_plane");
    opal_frame_desc_defaults(&frame_);
    frame_.clip_depth = 3;
    expect_rejected(render(), OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "frame->clip_depth");
    opal_frame_desc_defaults(&frame_);
    frame_.infinite_far = 2;
    expect_rejected(render(), OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "frame->infinite_far");
    opal_frame_desc_defaults(&frame_);
    frame_.viewport_width = 10;  // height 0
    expect_rejected(render(), OPAL_MESSAGE_ZERO_SIZE, "frame->viewport");
    opal_frame_desc_defaults(&frame_);
    frame_.reserved = 1;
    expect_rejected(render(), OPAL_MESSAGE_RESERVED_NOT_ZERO, "frame->reserved");
    opal_frame_desc_defaults(&frame_);
    opal_struct_header unknown = {12345, sizeof(opal_struct_header), nullptr};
    frame_.header.next = &unknown;
    expect_rejected(render(), OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT, "frame->header.next");
}

TEST_F(BadInput, SceneDesc) {
    expect_rejected(opal_test_scene_render(backend_, &frame_, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "scene");
    expect_rejected(opal_test_scene_render(nullptr, &frame_, &scene_), OPAL_MESSAGE_NULL_ARGUMENT, "backend");
    scene_.scene = OPAL_TEST_SCENE_MAX_ENUM;
    expect_rejected(render(), OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "scene->scene");
    opal_test_scene_desc_defaults(&scene_);
    scene_.clear = 3;
    expect_rejected(render(), OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "scene->clear");
    opal_test_scene_desc_defaults(&scene_);
    scene_.base_color[2] = NAN;
    expect_rejected(render(), OPAL_MESSAGE_NOT_FINITE, "scene->base_color");
    opal_test_scene_desc_defaults(&scene_);
    scene_.ambient = -1;
    expect_rejected(render(), OPAL_MESSAGE_NEGATIVE_VALUE, "scene->ambient");
    opal_test_scene_desc_defaults(&scene_);
    scene_.quad_distance = -2;
    expect_rejected(render(), OPAL_MESSAGE_NEGATIVE_VALUE, "scene->quad_distance");
    opal_test_scene_desc_defaults(&scene_);
    scene_.quad_distance = -INFINITY;
    expect_rejected(render(), OPAL_MESSAGE_NOT_FINITE, "scene->quad_distance");
    opal_test_scene_desc_defaults(&scene_);
    scene_.reserved = 2;
    expect_rejected(render(), OPAL_MESSAGE_RESERVED_NOT_ZERO, "scene->reserved");
    opal_test_scene_desc_defaults(&scene_);
    scene_.header.size = sizeof(scene_) + 4;  // claims fields this library does not know...
    struct Bigger {
        opal_test_scene_desc desc;
        uint32_t extra;
    } bigger{scene_, 1};                        // ...and sets them
    EXPECT_EQ(opal_test_scene_render(backend_, &frame_, &bigger.desc), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), OPAL_MESSAGE_WRONG_STRUCT_SIZE);
    bigger.extra = 0;                           // unknown but zero: accepted
    EXPECT_EQ(opal_test_scene_render(backend_, &frame_, &bigger.desc), OPAL_OK);
}

TEST_F(BadInput, ZeroFilledDescsMeanDefaults) {
    opal_test_scene_desc zero;
    std::memset(&zero, 0, sizeof(zero));
    zero.header = {OPAL_STRUCTURE_TYPE_TEST_SCENE_DESC, sizeof(zero), nullptr};
    opal_frame_desc frame;
    std::memset(&frame, 0, sizeof(frame));
    frame.header = {OPAL_STRUCTURE_TYPE_FRAME_DESC, sizeof(frame), nullptr};
    EXPECT_EQ(opal_test_scene_render(backend_, &frame, &zero), OPAL_OK) << opal_get_last_error_message();
    opal_context_desc context_desc;
    std::memset(&context_desc, 0, sizeof(context_desc));
    context_desc.header = {OPAL_STRUCTURE_TYPE_CONTEXT_DESC, sizeof(context_desc), nullptr};
    context_desc.header_version = OPAL_HEADER_VERSION;  // the handshake is the one required field
    opal_context context = nullptr;
    ASSERT_EQ(opal_context_create(&context_desc, &context), OPAL_OK);
    EXPECT_EQ(opal_context_destroy(context), OPAL_OK);
}

}  // namespace
