// Command-line parsing shared by palace's tools: "--name value" options, "--flag" switches and
// positional arguments, with errors that name the option (tools exit 2 on them). Short forms:
// -h (--help), -o (--output), and -q (--quiet) for tools that list a "quiet" flag. The rest of
// the command-line layer (RunTool, Fail, checked writes) is cli.hpp.
#pragma once

#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "palace/core/expected.hpp"

namespace palace::tools {

// The fields of a comma-separated list, empty ones kept (so "a,,b" and "a," can be refused by
// name); none for an empty text.
inline std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> fields;
  if (text.empty()) return fields;
  for (std::size_t start = 0;;) {
    const std::size_t comma = text.find(',', start);
    fields.push_back(text.substr(start, comma == std::string::npos ? comma : comma - start));
    if (comma == std::string::npos) return fields;
    start = comma + 1;
  }
}

class CliArgs {
 public:
  // value_options take one value ("--pose 1,2,3" or "--pose=1,2,3"); flags take none.
  static Expected<CliArgs> Parse(int argc, char** argv, const std::set<std::string>& value_options,
                                 const std::set<std::string>& flags) {
    CliArgs args;
    for (int i = 1; i < argc; ++i) {
      std::string a = argv[i];
      const bool quiet_short = a == "-q" && flags.count("quiet");
      if (a.rfind("--", 0) != 0 && !(a == "-o" || a == "-h" || quiet_short)) {
        args.m_positional.push_back(a);
        continue;
      }
      if (a == "-h") a = "--help";
      if (a == "-o") a = "--output";
      if (quiet_short) a = "--quiet";  // -q, for the tools that have a "quiet" flag
      std::optional<std::string> inline_value;
      if (const auto eq = a.find('='); eq != std::string::npos) {
        inline_value = a.substr(eq + 1);
        a = a.substr(0, eq);
      }
      const std::string name = a.substr(2);
      if (flags.count(name)) {
        if (inline_value) return Fail("--" + name + " takes no value");
        args.m_values[name] = "";
      } else if (value_options.count(name)) {
        if (inline_value) {
          args.m_values[name] = *inline_value;
        } else {
          if (i + 1 >= argc) return Fail("--" + name + " needs a value");
          args.m_values[name] = argv[++i];
        }
      } else {
        return Fail("unknown option '" + a + "' (see --help)");
      }
    }
    return args;
  }

  bool Has(const std::string& name) const { return m_values.count(name) > 0; }
  std::string Get(const std::string& name, const std::string& fallback = "") const {
    const auto it = m_values.find(name);
    return it == m_values.end() ? fallback : it->second;
  }
  const std::vector<std::string>& positional() const { return m_positional; }

  // A finite number in [lo, hi]; fallback when absent.
  Expected<double> Number(const std::string& name, double fallback, double lo, double hi) const {
    if (!Has(name)) return fallback;
    auto v = Numbers(name, 1);
    if (!v) return v.error();
    if ((*v)[0] < lo || (*v)[0] > hi)
      return Fail("--" + name + " must be in [" + Format(lo) + ", " + Format(hi) + "], got " +
                  Get(name));
    return (*v)[0];
  }
  // Exactly n comma-separated finite numbers.
  Expected<std::vector<double>> Numbers(const std::string& name, int n) const {
    std::vector<double> out;
    for (const std::string& field : SplitList(Get(name))) {
      char* end = nullptr;
      const double v = std::strtod(field.c_str(), &end);
      if (field.empty() || *end != '\0' || !std::isfinite(v))
        return Fail("--" + name + ": '" + field + "' is not a finite number");
      out.push_back(v);
    }
    if (static_cast<int>(out.size()) != n)
      return Fail("--" + name + " needs " + std::to_string(n) + " comma-separated numbers, got '" +
                  Get(name) + "'");
    return out;
  }

 private:
  static Error Fail(const std::string& message) {
    return Error{ErrorCode::kInvalidArgument, message};
  }
  static std::string Format(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }
  std::map<std::string, std::string> m_values;
  std::vector<std::string> m_positional;
};

}  // namespace palace::tools
