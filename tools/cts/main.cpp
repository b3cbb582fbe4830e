// opal-cts: Opal's conformance runner. Runs every registered test on each requested backend
// through a headless host, compares with CPU references and across backends, and writes
// report.json, junit.xml and failure images. Exit status 0 only when everything passed.
#include "cts.h"
#include "report.h"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fnmatch.h>
#include <memory>

using namespace opal;

namespace {

struct BackendRun {
    std::string name;
    std::unique_ptr<hosts::Host> host;
    // images kept per test for the cross-backend comparison
    std::map<std::string, std::map<std::string, cts::CrossBackendImage>> kept;
};

void log_to_stderr(uint32_t severity, uint32_t id, const char* message, void*) {
    if (severity >= OPAL_LOG_SEVERITY_WARNING) std::fprintf(stderr, "  opal[%u]: %s\n", id, message);
}

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void print_result(const cts::CaseResult& r) {
    std::printf("%-6s %-42s %-13s %7.3f s\n", r.passed ? "PASS" : "FAIL", r.test.c_str(), r.backend.c_str(), r.seconds);
    for (const std::string& f : r.failures) std::printf("         %s\n", f.c_str());
    std::fflush(stdout);
}

// Runs the selected tests on one backend; a backend that cannot start fails every test.
void run_backend(BackendRun& run, const std::vector<const cts::TestInfo*>& tests, const std::string& out_dir,
                 std::vector<cts::CaseResult>* results, cts::RunInfo* info) {
    std::string error;
    run.host = run.name == "gl" ? hosts::create_gl_host(&error) : hosts::create_vulkan_host(&error);
    opal_context context = nullptr;
    opal_backend backend = nullptr;
    if (run.host) {
        info->devices.emplace_back(run.name, run.host->description());
        opal_context_desc desc;
        opal_context_desc_defaults(&desc);
        desc.log_callback = log_to_stderr;
        if (opal_context_create(&desc, &context) != OPAL_OK ||
            run.host->create_backend(context, &backend) != OPAL_OK) {
            error = std::string("cannot create the Opal backend: ") + opal_get_last_error_message();
        }
    }
    for (const cts::TestInfo* test : tests) {
        cts::CaseResult result;
        result.test = test->name;
        result.backend = run.name;
        const auto start = std::chrono::steady_clock::now();
        if (!backend) {
            result.passed = false;
            result.failures.push_back("backend unavailable: " + error);
        } else {
            run.host->clear_debug_messages();
            cts::TestContext t(*run.host, context, backend, run.name, out_dir, &result);
            test->body(t);
            const uint32_t debug_messages = run.host->debug_message_count();
            t.metric_at_most("api_debug_messages", debug_messages, 0);
            if (debug_messages) result.failures.push_back(run.host->debug_messages());
            run.kept[test->name] = t.kept_images();
        }
        result.seconds = seconds_since(start);
        print_result(result);
        results->push_back(std::move(result));
    }
    if (backend) opal_backend_destroy(backend);
    if (context) opal_context_destroy(context);
}

// Compares every image two backends both kept for the same test.
void compare_backends(const BackendRun& a, const BackendRun& b, const std::string& out_dir,
                      std::vector<cts::CaseResult>* results) {
    for (const auto& [test, images] : a.kept) {
        auto other = b.kept.find(test);
        if (other == b.kept.end() || images.empty()) continue;
        cts::CaseResult result;
        result.test = test;
        result.backend = a.name + "-vs-" + b.name;
        for (const auto& [name, image] : images) {
            auto match = other->second.find(name);
            if (match == other->second.end()) {
                result.passed = false;
                result.failures.push_back(name + ": missing on " + b.name);
                continue;
            }
            tools::Image diff;
            const tools::Comparison c = tools::compare_images(image.image, match->second.image, image.channels,
                                                              image.max_abs_diff, image.max_failing_fraction, &diff, 16.0f);
            result.metrics.push_back({name + ".failing_fraction", c.failing_fraction, image.max_failing_fraction, "<=", c.passed});
            result.metrics.push_back({name + ".max_abs_diff", c.max_abs_diff, image.max_abs_diff, "info", true});
            if (!c.passed) {
                result.passed = false;
                char text[256];
                std::snprintf(text, sizeof(text), "%s: %.4f%% of pixels differ by more than %g between %s and %s (max %g)",
                              name.c_str(), c.failing_fraction * 100, image.max_abs_diff, a.name.c_str(), b.name.c_str(),
                              c.max_abs_diff);
                result.failures.push_back(text);
                const std::string base = out_dir + "/" + test + "." + result.backend + "." + name;
                for (const std::string& path :
                     cts::write_failure_images(base, image.image, match->second.image, diff, image.exposure))
                    result.artifacts.push_back(path);
            }
        }
        print_result(result);
        results->push_back(std::move(result));
    }
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"opal-cts: Opal conformance suite"};
    std::string backend = "all", filter = "*", out_dir = "cts-out";
    bool list = false;
    app.add_option("--backend", backend, "gl, vulkan or all")->check(CLI::IsMember({"gl", "vulkan", "all"}));
    app.add_option("--filter", filter, "run only tests whose name matches this glob");
    app.add_option("--out", out_dir, "directory for report.json, junit.xml and failure images");
    app.add_flag("--list", list, "list the tests and exit");
    CLI11_PARSE(app, argc, argv);

    std::vector<const cts::TestInfo*> tests;
    for (const cts::TestInfo& test : cts::registry())
        if (fnmatch(filter.c_str(), test.name.c_str(), 0) == 0) tests.push_back(&test);
    if (list) {
        for (const cts::TestInfo* test : tests) std::printf("%-42s %s\n", test->name.c_str(), test->description.c_str());
        return 0;
    }
    if (tests.empty()) {
        std::fprintf(stderr, "opal-cts: no test matches --filter %s\n", filter.c_str());
        return 2;
    }
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    if (ec) {
        std::fprintf(stderr, "opal-cts: cannot create %s: %s\n", out_dir.c_str(), ec.message().c_str());
        return 2;
    }

    cts::RunInfo info;
    const uint32_t version = opal_get_version();
    info.opal_version = std::to_string(OPAL_VERSION_GET_MAJOR(version)) + "." +
                        std::to_string(OPAL_VERSION_GET_MINOR(version)) + "." + std::to_string(OPAL_VERSION_GET_PATCH(version));
    std::vector<BackendRun> runs;
    if (backend == "gl" || backend == "all") runs.push_back(BackendRun{"gl", nullptr, {}});
    if (backend == "vulkan" || backend == "all") runs.push_back(BackendRun{"vulkan", nullptr, {}});

    std::vector<cts::CaseResult> results;
    for (BackendRun& run : runs) run_backend(run, tests, out_dir, &results, &info);
    if (runs.size() == 2) compare_backends(runs[0], runs[1], out_dir, &results);

    size_t failed = 0;
    for (const cts::CaseResult& r : results) failed += r.passed ? 0 : 1;
    const bool json_ok = cts::write_json_report(out_dir + "/report.json", info, results);
    const bool junit_ok = cts::write_junit_report(out_dir + "/junit.xml", results);
    for (const auto& [name, device] : info.devices) std::printf("device %-7s %s\n", name.c_str(), device.c_str());
    std::printf("%zu passed, %zu failed\n", results.size() - failed, failed);
    std::printf("report: %s/report.json, %s/junit.xml\n", out_dir.c_str(), out_dir.c_str());
    if (!json_ok || !junit_ok) {
        std::fprintf(stderr, "opal-cts: cannot write the reports into %s\n", out_dir.c_str());
        return 2;
    }
    return failed == 0 ? 0 : 1;
}
