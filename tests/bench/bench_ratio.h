// A Google Benchmark console reporter that also prints, after the table, the ratio of each
// measured benchmark's time per iteration to its baseline's, both measured in this process.
// Benchmarks compared this way do the same amount of work per iteration (same bytes read,
// same rays cast), so the ratio of times is the inverse ratio of throughputs.
#pragma once

#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace opal::bench {

class RatioReporter : public benchmark::ConsoleReporter {
public:
    struct Pair {
        std::string measured, baseline;
        bool efficiency;  // print baseline / measured (a fraction of the baseline's speed) instead
    };
    explicit RatioReporter(std::vector<Pair> pairs) : pairs_(std::move(pairs)) {}

    void ReportRuns(const std::vector<Run>& runs) override {
        ConsoleReporter::ReportRuns(runs);
        for (const Run& run : runs)
            if (!run.error_occurred && run.iterations > 0)
                seconds_[run.benchmark_name()] = run.real_accumulated_time / double(run.iterations);
    }
    void Finalize() override {
        ConsoleReporter::Finalize();
        for (const Pair& pair : pairs_) {
            const auto m = seconds_.find(pair.measured), b = seconds_.find(pair.baseline);
            if (m == seconds_.end() || b == seconds_.end()) continue;
            if (pair.efficiency)
                std::printf("efficiency %s vs %s = %.3f\n", pair.measured.c_str(), pair.baseline.c_str(),
                            b->second / m->second);
            else
                std::printf("ratio %s / %s = %.2f\n", pair.measured.c_str(), pair.baseline.c_str(),
                            m->second / b->second);
        }
    }

private:
    std::vector<Pair> pairs_;
    std::map<std::string, double> seconds_;
};

// Initialises Google Benchmark, runs every registered benchmark through a RatioReporter.
inline int run_with_ratios(int argc, char** argv, std::vector<RatioReporter::Pair> pairs) {
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    RatioReporter reporter(std::move(pairs));
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    return 0;
}

}  // namespace opal::bench
