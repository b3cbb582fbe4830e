#include "report.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

namespace opal::cts {
namespace {

std::string json_string(const std::string& text) {
    std::string out = "\"";
    for (unsigned char c : text) {
        switch (c) {
            case '"': out += "\\\""; break;
            case '\\': out += "\\\\"; break;
            case '\n': out += "\\n"; break;
            case '\t': out += "\\t"; break;
            default:
                if (c < 0x20) {
                    char buffer[8];
                    std::snprintf(buffer, sizeof(buffer), "\\u%04x", c);
                    out += buffer;
                } else {
                    out += char(c);
                }
        }
    }
    return out + "\"";
}

std::string json_number(double value) {
    if (!std::isfinite(value)) return "null";
    char buffer[32];
    std::snprintf(buffer, sizeof(buffer), "%.9g", value);
    return buffer;
}

std::string xml_escape(const std::string& text) {
    std::string out;
    for (char c : text) {
        switch (c) {
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '&': out += "&amp;"; break;
            case '"': out += "&quot;"; break;
            default: out += c;
        }
    }
    return out;
}

}  // namespace

bool write_json_report(const std::string& path, const RunInfo& info, const std::vector<CaseResult>& results) {
    std::ofstream out(path);
    if (!out) return false;
    size_t failed = 0;
    for (const CaseResult& r : results) failed += r.passed ? 0 : 1;
    out << "{\n  \"opal_version\": " << json_string(info.opal_version) << ",\n  \"devices\": {";
    for (size_t i = 0; i < info.devices.size(); ++i)
        out << (i ? ", " : "") << json_string(info.devices[i].first) << ": " << json_string(info.devices[i].second);
    out << "},\n  \"summary\": {\"total\": " << results.size() << ", \"passed\": " << results.size() - failed
        << ", \"failed\": " << failed << "},\n  \"results\": [\n";
    for (size_t i = 0; i < results.size(); ++i) {
        const CaseResult& r = results[i];
        out << "    {\"test\": " << json_string(r.test) << ", \"backend\": " << json_string(r.backend)
            << ", \"passed\": " << (r.passed ? "true" : "false") << ", \"seconds\": " << json_number(r.seconds)
            << ",\n     \"metrics\": [";
        for (size_t m = 0; m < r.metrics.size(); ++m) {
            const Metric& metric = r.metrics[m];
            out << (m ? ",\n                 " : "") << "{\"name\": " << json_string(metric.name)
                << ", \"value\": " << json_number(metric.value) << ", \"threshold\": " << json_number(metric.threshold)
                << ", \"comparison\": " << json_string(metric.comparison)
                << ", \"passed\": " << (metric.passed ? "true" : "false") << "}";
        }
        out << "],\n     \"failures\": [";
        for (size_t f = 0; f < r.failures.size(); ++f) out << (f ? ", " : "") << json_string(r.failures[f]);
        out << "],\n     \"artifacts\": [";
        for (size_t a = 0; a < r.artifacts.size(); ++a) out << (a ? ", " : "") << json_string(r.artifacts[a]);
        out << "]}" << (i + 1 < results.size() ? "," : "") << "\n";
    }
    out << "  ]\n}\n";
    return bool(out);
}

bool write_junit_report(const std::string& path, const std::vector<CaseResult>& results) {
    std::map<std::string, std::vector<const CaseResult*>> suites;
    for (const CaseResult& r : results) suites[r.backend].push_back(&r);
    std::ofstream out(path);
    if (!out) return false;
    out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"opal-cts\">\n";
    for (const auto& [backend, cases] : suites) {
        size_t failures = 0;
        double seconds = 0;
        for (const CaseResult* r : cases) {
            failures += r->passed ? 0 : 1;
            seconds += r->seconds;
        }
        out << "  <testsuite name=\"opal-cts." << xml_escape(backend) << "\" tests=\"" << cases.size()
            << "\" failures=\"" << failures << "\" errors=\"0\" skipped=\"0\" time=\"" << json_number(seconds) << "\">\n";
        for (const CaseResult* r : cases) {
            out << "    <testcase classname=\"opal-cts." << xml_escape(backend) << "\" name=\"" << xml_escape(r->test)
                << "\" time=\"" << json_number(r->seconds) << "\">";
            if (!r->passed) {
                std::ostringstream message;
                for (const std::string& f : r->failures) message << f << "\n";
                out << "\n      <failure message=\"" << xml_escape(r->failures.empty() ? "failed" : r->failures[0])
                    << "\">" << xml_escape(message.str()) << "</failure>\n    ";
            }
            out << "</testcase>\n";
        }
        out << "  </testsuite>\n";
    }
    out << "</testsuites>\n";
    return bool(out);
}

}  // namespace opal::cts
