#include "cts.h"

#include "capi/handles.h"

#include <cstdio>

namespace opal::cts {

std::vector<TestInfo>& registry() {
    static std::vector<TestInfo> tests;
    return tests;
}

TestContext::TestContext(hosts::Host& host, opal_context context, opal_backend backend, const std::string& backend_name,
                         const std::string& out_dir, CaseResult* result)
    : host_(host), context_(context), backend_(backend), backend_name_(backend_name), out_dir_(out_dir), result_(result) {}

rhi::Device& TestContext::device() { return *capi::device_of(backend_); }

bool TestContext::check(bool condition, const std::string& what) {
    if (!condition) {
        result_->passed = false;
        result_->failures.push_back(what);
    }
    return condition;
}

bool TestContext::check_ok(opal_result result, const char* call) {
    if (result == OPAL_OK) return true;
    return check(false, std::string(call) + " returned " + opal_result_string(result) + ": " +
                            opal_get_last_error_message());
}

void TestContext::metric_at_most(const std::string& name, double value, double threshold) {
    const bool passed = value <= threshold;
    result_->metrics.push_back(Metric{name, value, threshold, "<=", passed});
    if (!passed) check(false, name + " = " + std::to_string(value) + " exceeds " + std::to_string(threshold));
}

void TestContext::metric_at_least(const std::string& name, double value, double threshold) {
    const bool passed = value >= threshold;
    result_->metrics.push_back(Metric{name, value, threshold, ">=", passed});
    if (!passed) check(false, name + " = " + std::to_string(value) + " is below " + std::to_string(threshold));
}

std::string TestContext::artifact_path(const std::string& name) const {
    return out_dir_ + "/" + result_->test + "." + backend_name_ + "." + name;
}

std::vector<std::string> write_failure_images(const std::string& base, const tools::Image& actual,
                                              const tools::Image& expected, const tools::Image& diff, float exposure) {
    std::vector<std::string> written;
    const std::pair<const char*, const tools::Image*> images[3] = {
        {".actual.png", &actual}, {".expected.png", &expected}, {".diff.png", &diff}};
    for (const auto& [suffix, image] : images) {
        std::string error;
        const std::string path = base + suffix;
        if (image->width && tools::write_png(path, *image, suffix[1] == 'd' ? 1.0f : exposure, &error))
            written.push_back(path);
    }
    return written;
}

bool TestContext::compare_image(const std::string& name, const tools::Image& actual, const tools::Image& expected,
                                uint32_t channels, double max_abs_diff, double max_failing_fraction, float exposure) {
    tools::Image diff;
    const tools::Comparison c =
        tools::compare_images(actual, expected, channels, max_abs_diff, max_failing_fraction, &diff, 16.0f);
    result_->metrics.push_back(Metric{name + ".failing_fraction", c.failing_fraction, max_failing_fraction, "<=", c.passed});
    result_->metrics.push_back(Metric{name + ".max_abs_diff", c.max_abs_diff, max_abs_diff, "info", true});
    result_->metrics.push_back(Metric{name + ".rmse", c.rmse, 0, "info", true});
    if (!c.passed) {
        char text[256];
        std::snprintf(text, sizeof(text), "%s: %.4f%% of pixels differ by more than %g (max %g)", name.c_str(),
                      c.failing_fraction * 100.0, max_abs_diff, c.max_abs_diff);
        check(false, text);
        for (const std::string& path : write_failure_images(artifact_path(name), actual, expected, diff, exposure))
            result_->artifacts.push_back(path);
    }
    return c.passed;
}

void TestContext::keep_for_cross_backend(const std::string& name, const tools::Image& image, uint32_t channels,
                                         double max_abs_diff, double max_failing_fraction, float exposure) {
    kept_[name] = CrossBackendImage{image, channels, max_abs_diff, max_failing_fraction, exposure};
}

}  // namespace opal::cts
