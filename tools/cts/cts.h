// The conformance suite's test API. A test body runs once per backend against a headless host
// (tools/hosts) through the C ABI and, where it checks RHI behaviour, the backend's RHI device.
// It records metrics with thresholds; images are compared against CPU references and kept for
// the cross-backend comparison (GL against Vulkan) the runner does after all backends ran.
#pragma once

#include "common/image.h"
#include "hosts/host.h"
#include "rhi/rhi.h"

#include <opal/opal.h>

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace opal::cts {

struct Metric {
    std::string name;
    double value = 0;
    double threshold = 0;
    std::string comparison;  // "<=" or ">="
    bool passed = false;
};

struct CaseResult {
    std::string test;
    std::string backend;  // "gl", "vulkan" or "gl-vs-vulkan"
    bool passed = true;
    double seconds = 0;
    std::vector<Metric> metrics;
    std::vector<std::string> failures;   // human-readable reasons
    std::vector<std::string> artifacts;  // files written for failures
};

// An image a test offers for the comparison between backends, with its tolerance.
struct CrossBackendImage {
    tools::Image image;
    uint32_t channels = 4;
    double max_abs_diff = 0;
    double max_failing_fraction = 0;
    float exposure = 1;
};

class TestContext {
public:
    TestContext(hosts::Host& host, opal_context context, opal_backend backend, const std::string& backend_name,
                const std::string& out_dir, CaseResult* result);

    hosts::Host& host() { return host_; }
    opal_context context() { return context_; }
    opal_backend backend() { return backend_; }
    rhi::Device& device();
    const std::string& backend_name() const { return backend_name_; }
    bool is_vulkan() const { return host_.type() == OPAL_BACKEND_TYPE_VULKAN; }

    // Records a failure unless `condition`; returns `condition`.
    bool check(bool condition, const std::string& what);
    // Records a failure naming the call and Opal's last error unless result == OPAL_OK.
    bool check_ok(opal_result result, const char* call);
    void metric_at_most(const std::string& name, double value, double threshold);
    void metric_at_least(const std::string& name, double value, double threshold);

    // Compares with a reference; on failure writes NAME.actual/expected/diff.png.
    bool compare_image(const std::string& name, const tools::Image& actual, const tools::Image& expected,
                       uint32_t channels, double max_abs_diff, double max_failing_fraction, float exposure = 1.0f);
    void keep_for_cross_backend(const std::string& name, const tools::Image& image, uint32_t channels,
                                double max_abs_diff, double max_failing_fraction, float exposure = 1.0f);

    const std::map<std::string, CrossBackendImage>& kept_images() const { return kept_; }
    std::string artifact_path(const std::string& name) const;

private:
    hosts::Host& host_;
    opal_context context_;
    opal_backend backend_;
    std::string backend_name_;
    std::string out_dir_;
    CaseResult* result_;
    std::map<std::string, CrossBackendImage> kept_;
};

using TestFunction = void (*)(TestContext&);

struct TestInfo {
    std::string name;
    std::string description;
    TestFunction body;
};

std::vector<TestInfo>& registry();

struct Registrar {
    Registrar(const char* name, const char* description, TestFunction body) {
        registry().push_back(TestInfo{name, description, body});
    }
};

// Writes a PNG trio (actual, expected, diff) for a failed comparison and returns their paths.
std::vector<std::string> write_failure_images(const std::string& base, const tools::Image& actual,
                                              const tools::Image& expected, const tools::Image& diff, float exposure);

}  // namespace opal::cts

#define OPAL_CTS_CONCAT_INNER(a, b) a##b
#define OPAL_CTS_CONCAT(a, b) OPAL_CTS_CONCAT_INNER(a, b)
// Defines and registers a conformance test: OPAL_CTS_TEST(my_test, "foundation.my_test", "what it proves") { ... }
#define OPAL_CTS_TEST(identifier, name, description)                                                  \
    static void identifier(::opal::cts::TestContext& t);                                            \
    static ::opal::cts::Registrar OPAL_CTS_CONCAT(identifier, _registrar)(name, description, identifier); \
    static void identifier(::opal::cts::TestContext& t)
