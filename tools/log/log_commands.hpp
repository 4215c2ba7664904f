// palace_log's commands (tools/palace_log.cpp runs them; docs/logs.md describes them). Each
// takes its command line from the command's name on (args[0]) and returns the exit status.
#pragma once

#include <string>
#include <vector>

namespace palace::tools::log {

int RunInfo(const std::vector<std::string>& args);
int RunTypes(const std::vector<std::string>& args);
int RunCut(const std::vector<std::string>& args);
int RunCsv(const std::vector<std::string>& args);      // log_export.cpp
int RunImages(const std::vector<std::string>& args);   // log_export.cpp
int RunCompare(const std::vector<std::string>& args);  // log_compare.cpp

}  // namespace palace::tools::log
