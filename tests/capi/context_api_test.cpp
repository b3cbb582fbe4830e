// The core C ABI: version handshake, results, last error, logging, allocation callbacks,
// lifetime rules. Runs on the null backend.
#include <opal/opal.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

namespace {

struct CountingAllocator {
    size_t allocations = 0, frees = 0, live_bytes = 0;
    bool fail = false;
};

void* counting_allocate(size_t size, size_t alignment, void* user) {
    auto* counter = static_cast<CountingAllocator*>(user);
    if (counter->fail) return nullptr;
    ++counter->allocations;
    counter->live_bytes += size;
    return std::aligned_alloc(alignment < 16 ? 16 : alignment, (size + 63) / 64 * 64);
}

void counting_free(void* memory, size_t size, void* user) {
    auto* counter = static_cast<CountingAllocator*>(user);
    ++counter->frees;
    counter->live_bytes -= size;
    std::free(memory);
}

struct LogRecord {
    uint32_t severity, id;
    std::string text;
};

void record_log(uint32_t severity, uint32_t id, const char* message, void* user) {
    static_cast<std::vector<LogRecord>*>(user)->push_back({severity, id, message});
}

}  // namespace

TEST(ContextApi, VersionIsTheHeaderVersion) {
    EXPECT_EQ(opal_get_version(), OPAL_HEADER_VERSION);
    EXPECT_EQ(OPAL_VERSION_GET_MAJOR(OPAL_MAKE_VERSION(3, 7, 11)), 3u);
    EXPECT_EQ(OPAL_VERSION_GET_MINOR(OPAL_MAKE_VERSION(3, 7, 11)), 7u);
    EXPECT_EQ(OPAL_VERSION_GET_PATCH(OPAL_MAKE_VERSION(3, 7, 11)), 11u);
}

TEST(ContextApi, ResultStringsAreStableAndUnknownCodesAreNamedUnknown) {
    EXPECT_STREQ(opal_result_string(OPAL_OK), "OPAL_OK");
    EXPECT_STREQ(opal_result_string(OPAL_ERROR_CORRUPT_DATA), "OPAL_ERROR_CORRUPT_DATA");
    EXPECT_STREQ(opal_result_string(OPAL_ERROR_CANCELLED), "OPAL_ERROR_CANCELLED");
    EXPECT_STREQ(opal_result_string(static_cast<opal_result>(-999)), "OPAL_ERROR_UNKNOWN");
    EXPECT_EQ(OPAL_ERROR_INVALID_ARGUMENT, -1);
    EXPECT_EQ(OPAL_ERROR_CANCELLED, -9);
    EXPECT_EQ(sizeof(opal_result), 4u);
}

TEST(ContextApi, HandshakeAcceptsThisMajorAndRejectsOthers) {
    opal_context_desc desc;
    ASSERT_EQ(opal_context_desc_defaults(&desc), OPAL_OK);
    opal_context context = nullptr;
    desc.header_version = OPAL_MAKE_VERSION(OPAL_VERSION_MAJOR + 1, 0, 0);
    EXPECT_EQ(opal_context_create(&desc, &context), OPAL_ERROR_VERSION_MISMATCH);
    EXPECT_EQ(context, nullptr);
    EXPECT_EQ(opal_get_last_message_id(), OPAL_MESSAGE_VERSION_MISMATCH);
    EXPECT_NE(std::strstr(opal_get_last_error_message(), "major"), nullptr);
    desc.header_version = 0;
    EXPECT_EQ(opal_context_create(&desc, &context), OPAL_ERROR_INVALID_ARGUMENT);
    desc.header_version = OPAL_MAKE_VERSION(OPAL_VERSION_MAJOR, OPAL_VERSION_MINOR + 1, 0);  // newer minor: fine
    ASSERT_EQ(opal_context_create(&desc, &context), OPAL_OK);
    EXPECT_EQ(opal_context_destroy(context), OPAL_OK);
}

TEST(ContextApi, AllocationCallbacksSeeEveryAllocationAndGetEverythingBack) {
    CountingAllocator counter;
    std::vector<LogRecord> log;
    opal_context_desc desc;
    opal_context_desc_defaults(&desc);
    desc.allocate = counting_allocate;
    desc.free = counting_free;
    desc.allocator_user_data = &counter;
    desc.log_callback = record_log;
    desc.log_user_data = &log;
    opal_context context = nullptr;
    ASSERT_EQ(opal_context_create(&desc, &context), OPAL_OK);
    opal_null_backend_desc null_desc;
    opal_null_backend_desc_defaults(&null_desc);
    opal_backend backend = nullptr;
    ASSERT_EQ(opal_backend_create_null(context, &null_desc, &backend), OPAL_OK);
    opal_frame_desc frame;
    opal_frame_desc_defaults(&frame);
    opal_test_scene_desc scene;
    opal_test_scene_desc_defaults(&scene);
    EXPECT_EQ(opal_test_scene_render(backend, &frame, &scene), OPAL_OK);
    opal_memory_usage usage;
    usage.header = {OPAL_STRUCTURE_TYPE_MEMORY_USAGE, sizeof(usage), nullptr};
    ASSERT_EQ(opal_backend_get_memory_usage(backend, &usage), OPAL_OK);
    EXPECT_EQ(usage.buffer_count, 5u);  // both scenes' vertices and indices, and the uniforms
    EXPECT_GT(usage.buffer_bytes, 1000u);
    EXPECT_EQ(opal_backend_destroy(backend), OPAL_OK);
    EXPECT_EQ(opal_context_destroy(context), OPAL_OK);
    EXPECT_GE(counter.allocations, 5u);
    EXPECT_EQ(counter.allocations, counter.frees);
    EXPECT_EQ(counter.live_bytes, 0u);
    ASSERT_GE(log.size(), 2u);
    EXPECT_EQ(log[0].id, OPAL_MESSAGE_CONTEXT_CREATED);
    EXPECT_EQ(log[0].severity, OPAL_LOG_SEVERITY_INFO);
    EXPECT_EQ(log[1].id, OPAL_MESSAGE_BACKEND_CREATED);
}

TEST(ContextApi, FailingAllocatorGivesOutOfMemoryAndNoHandle) {
    CountingAllocator counter;
    counter.fail = true;
    opal_context_desc desc;
    opal_context_desc_defaults(&desc);
    desc.allocate = counting_allocate;
    desc.free = counting_free;
    desc.allocator_user_data = &counter;
    opal_context context = reinterpret_cast<opal_context>(0x1);
    EXPECT_EQ(opal_context_create(&desc, &context), OPAL_ERROR_OUT_OF_MEMORY);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_OUT_OF_MEMORY)) << opal_get_last_error_message();
    EXPECT_EQ(context, nullptr);
    // A backend whose allocation fails after the context was created.
    counter.fail = false;
    ASSERT_EQ(opal_context_create(&desc, &context), OPAL_OK);
    counter.fail = true;
    opal_null_backend_desc null_desc;
    opal_null_backend_desc_defaults(&null_desc);
    opal_backend backend = nullptr;
    EXPECT_EQ(opal_backend_create_null(context, &null_desc, &backend), OPAL_ERROR_OUT_OF_MEMORY);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_OUT_OF_MEMORY)) << opal_get_last_error_message();
    EXPECT_EQ(backend, nullptr);
    counter.fail = false;
    EXPECT_EQ(opal_context_destroy(context), OPAL_OK);
    EXPECT_EQ(counter.allocations, counter.frees);
    desc.free = nullptr;
    EXPECT_EQ(opal_context_create(&desc, &context), OPAL_ERROR_INVALID_ARGUMENT);
}

TEST(ContextApi, LifetimeRulesAreEnforced) {
    std::vector<LogRecord> log;
    opal_context_desc desc;
    opal_context_desc_defaults(&desc);
    desc.log_callback = record_log;
    desc.log_user_data = &log;
    desc.log_min_severity = OPAL_LOG_SEVERITY_ERROR;
    opal_context context = nullptr;
    ASSERT_EQ(opal_context_create(&desc, &context), OPAL_OK);
    EXPECT_TRUE(log.empty());  // the INFO message is below the threshold
    opal_null_backend_desc null_desc;
    opal_null_backend_desc_defaults(&null_desc);
    opal_backend backend = nullptr;
    ASSERT_EQ(opal_backend_create_null(context, &null_desc, &backend), OPAL_OK);
    EXPECT_EQ(opal_context_destroy(context), OPAL_ERROR_INVALID_STATE);
    EXPECT_EQ(opal_get_last_message_id(), OPAL_MESSAGE_OBJECTS_STILL_ALIVE);
    ASSERT_EQ(log.size(), 1u);
    EXPECT_EQ(log[0].severity, OPAL_LOG_SEVERITY_ERROR);
    EXPECT_EQ(log[0].id, OPAL_MESSAGE_OBJECTS_STILL_ALIVE);
    EXPECT_EQ(opal_backend_destroy(backend), OPAL_OK);
    EXPECT_EQ(opal_backend_destroy(backend), OPAL_ERROR_INVALID_ARGUMENT);  // stale handle
    EXPECT_EQ(opal_get_last_message_id(), OPAL_MESSAGE_INVALID_HANDLE);
    EXPECT_EQ(opal_context_destroy(context), OPAL_OK);
    EXPECT_EQ(opal_context_destroy(context), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), OPAL_MESSAGE_INVALID_HANDLE);
}

TEST(ContextApi, BackendInfoOfTheNullBackend) {
    opal_context_desc desc;
    opal_context_desc_defaults(&desc);
    opal_context context = nullptr;
    ASSERT_EQ(opal_context_create(&desc, &context), OPAL_OK);
    opal_null_backend_desc null_desc;
    opal_null_backend_desc_defaults(&null_desc);
    opal_backend backend = nullptr;
    ASSERT_EQ(opal_backend_create_null(context, &null_desc, &backend), OPAL_OK);
    opal_backend_info info;
    std::memset(&info, 0xAB, sizeof(info));
    info.header = {OPAL_STRUCTURE_TYPE_BACKEND_INFO, sizeof(info), nullptr};
    ASSERT_EQ(opal_backend_get_info(backend, &info), OPAL_OK);
    EXPECT_EQ(info.backend_type, uint32_t(OPAL_BACKEND_TYPE_NULL));
    EXPECT_STREQ(info.device_name, "Opal null backend");
    opal_backend_destroy(backend);
    opal_context_destroy(context);
}

TEST(ContextApi, LastErrorIsPerThread) {
    EXPECT_EQ(opal_context_destroy(nullptr), OPAL_ERROR_INVALID_ARGUMENT);
    const std::string main_message = opal_get_last_error_message();
    std::string worker_message;
    uint32_t worker_id = 0;
    std::thread worker([&] {
        opal_context_desc desc;
        opal_context_desc_defaults(&desc);
        desc.header_version = OPAL_MAKE_VERSION(OPAL_VERSION_MAJOR + 1, 0, 0);
        opal_context context = nullptr;
        EXPECT_EQ(opal_context_create(&desc, &context), OPAL_ERROR_VERSION_MISMATCH);
        worker_message = opal_get_last_error_message();
        worker_id = opal_get_last_message_id();
    });
    worker.join();
    EXPECT_EQ(worker_id, uint32_t(OPAL_MESSAGE_VERSION_MISMATCH));
    EXPECT_NE(worker_message, main_message);
    EXPECT_EQ(opal_get_last_error_message(), main_message);  // untouched by the worker's failure
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_NULL_ARGUMENT));
}

TEST(ContextApi, SeparateContextsWorkFromSeparateThreadsAtOnce) {
    constexpr int kThreads = 4, kFrames = 200;
    int failures[kThreads] = {};
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t)
        threads.emplace_back([t, &failures] {
            opal_context_desc desc;
            opal_context_desc_defaults(&desc);
            opal_context context = nullptr;
            opal_backend backend = nullptr;
            opal_null_backend_desc null_desc;
            opal_null_backend_desc_defaults(&null_desc);
            if (opal_context_create(&desc, &context) != OPAL_OK ||
                opal_backend_create_null(context, &null_desc, &backend) != OPAL_OK) {
                ++failures[t];
                return;
            }
            opal_frame_desc frame;
            opal_frame_desc_defaults(&frame);
            opal_test_scene_desc scene;
            opal_test_scene_desc_defaults(&scene);
            for (int i = 0; i < kFrames; ++i) {
                scene.scene = uint32_t(i % 2);
                if (opal_test_scene_render(backend, &frame, &scene) != OPAL_OK) ++failures[t];
                // Each thread's own errors stay its own while the others run.
                if (opal_backend_destroy(nullptr) != OPAL_ERROR_INVALID_ARGUMENT ||
                    opal_get_last_message_id() != OPAL_MESSAGE_NULL_ARGUMENT)
                    ++failures[t];
            }
            if (opal_backend_destroy(backend) != OPAL_OK || opal_context_destroy(context) != OPAL_OK) ++failures[t];
        });
    for (std::thread& thread : threads) thread.join();
    for (int t = 0; t < kThreads; ++t) EXPECT_EQ(failures[t], 0) << "thread " << t;
}
