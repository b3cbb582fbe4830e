// report.json and junit.xml for a conformance run.
#pragma once

#include "cts.h"

#include <string>
#include <vector>

namespace opal::cts {

struct RunInfo {
    std::string opal_version;
    std::vector<std::pair<std::string, std::string>> devices;  // backend name, device description
};

bool write_json_report(const std::string& path, const RunInfo& info, const std::vector<CaseResult>& results);
bool write_junit_report(const std::string& path, const std::vector<CaseResult>& results);

}  // namespace opal::cts
