// palace_log csv and images: one channel's messages as CSV rows, stereo pairs as PNG files.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/core.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "cli.hpp"
#include "log_cli.hpp"
#include "log_commands.hpp"
#include "message_types.hpp"
#include "palace/bus/image_codec.hpp"
#include "palace/io/image_file.hpp"

namespace palace::tools::log {
namespace {

constexpr const char* kCsvUsage = R"(usage: palace_log csv LOG --channel NAME [-o FILE]

One row per message of the channel (a palace type), after a header row. Columns: log_time_s
(the event's timestamp, s since the log's first event, to the µs), log_utime (the event's
timestamp, µs), then the message's fields in the .lcm's order, flattened: a fixed array as
name_0, name_1, ...; a variable-length array likewise, to the channel's longest (shorter ones
end in empty cells); a nested message as name_field (waypoints_0_yaw_rad); a byte array as
its length only (left_data_bytes); booleans as 0/1; numbers in their shortest exact form;
strings quoted where RFC 4180 needs it. Lines end in LF. Messages that do not decode are left
out and named on stderr.

  --channel NAME   the channel (its type from its first message's fingerprint)
  -o, --output FILE  (default: stdout)
Exit status: 0 written, 1 LOG missing or damaged, the channel missing or not a palace type,
or messages that did not decode (the rest still written), 2 bad command line.
)";

constexpr const char* kImagesUsage =
    R"(usage: palace_log images LOG -o DIR [--channel NAME] [--every N] [--from S] [--to S]

Decode the stereo pairs (stereo_image_pair_t, any encoding) and write each as
DIR/SSSSSSSS_left.png and DIR/SSSSSSSS_right.png, SSSSSSSS the message's seq as 8 digits at
least (00000042; a seq seen before in this run gets _INDEX appended, INDEX the message's
place on the channel from 0), and DIR/images.csv: index, seq, utime (the message's, µs),
log_time_s, width, height, encoding, left_file, right_file (names within DIR). PNG is
lossless: gray8 and PNG pairs come out pixel for pixel; JPEG as decoded. Existing files are
overwritten.

  -o, --output DIR   created if missing
  --channel NAME     (default PALACE_STEREO_IMAGES)
  --every N          every N-th pair in the time range, from its first (default 1)
  --from S, --to S   s since the log's first event, from inclusive, to exclusive
  -q, --quiet        no progress or summary on stderr
Exit status: 0 written, 1 LOG missing or damaged, no such channel, or pairs that did not
decode (the rest still written), 2 bad command line.
)";

// csv's first pass: the channel's type and longest arrays, and the log's first event.
struct CsvPlan {
  const MessageType* type = nullptr;
  std::int64_t fingerprint = 0;
  ArrayShape shape;
  std::int64_t start_utime = 0;
  long count = 0;
  long undecodable = 0;
  bool damaged = false;
};

Expected<CsvPlan> PlanCsv(const std::string& path, const std::string& channel) {
  auto reader = EventLogReader::Open(path);
  if (!reader) return reader.error();
  CsvPlan plan;
  UndecodableReport report(path);
  std::set<std::string> others;
  LogEvent e;
  for (long events = 0; reader->Next(&e); ++events) {
    if (events == 0) plan.start_utime = e.utime;
    if (e.channel != channel) {
      others.insert(e.channel);
      continue;
    }
    ++plan.count;
    const auto fingerprint = Fingerprint(e.data);
    if (!fingerprint) {
      report.Add(e, "shorter than a fingerprint (" + std::to_string(e.data.size()) + " B)");
      continue;
    }
    if (plan.type == nullptr) {
      plan.type = FindMessageType(*fingerprint);
      plan.fingerprint = *fingerprint;
      if (plan.type == nullptr)
        return MakeError(ErrorCode::kUnsupported,
                         path + ": channel " + channel + " carries messages of fingerprint " +
                             FingerprintHex(*fingerprint) +
                             ", not a palace type ('palace_log types' lists them)");
    }
    if (*fingerprint != plan.fingerprint) {
      report.Add(e, "fingerprint " + FingerprintHex(*fingerprint) + ", not the channel's " +
                        plan.type->name);
      continue;
    }
    if (auto row = plan.type->flatten(e.data.data(), e.data.size(), nullptr, &plan.shape); !row)
      report.Add(e, std::string("not a ") + plan.type->name + ": " + row.error().message);
  }
  report.Finish();
  plan.undecodable = report.count();
  plan.damaged = ReportDamage(*reader);
  if (plan.count == 0) {
    std::string names;
    for (const std::string& n : others)
      names += (names.empty() ? "" : ", ") + n;
    return MakeError(ErrorCode::kNotFound, path + ": no channel " + channel + " (its channels: " +
                                               (names.empty() ? "none" : names) + ")");
  }
  return plan;
}

void WriteCsvLine(const Row& row, std::ostream& out, const char* first, bool names) {
  out << first;
  for (const Cell& c : row)
    out << ',' << (names ? c.name : c.value);
  out << '\n';
}

Status WriteCsv(const std::string& path, const std::string& channel, const CsvPlan& plan,
                std::ostream& out) {
  auto reader = EventLogReader::Open(path);
  if (!reader) return reader.error();
  if (plan.type == nullptr) {  // every message too short: the header alone
    out << "log_time_s,log_utime\n";
    return Status::Ok();
  }
  WriteCsvLine(plan.type->blank(plan.shape), out, "log_time_s,log_utime", true);
  LogEvent e;
  char first[64];
  while (reader->Next(&e)) {
    if (e.channel != channel || Fingerprint(e.data) != plan.fingerprint) continue;
    auto row = plan.type->flatten(e.data.data(), e.data.size(), &plan.shape, nullptr);
    if (!row) continue;  // reported by PlanCsv
    std::snprintf(first, sizeof first, "%.6f,%lld", SinceStartS(e.utime, plan.start_utime),
                  static_cast<long long>(e.utime));
    WriteCsvLine(*row, out, first, false);
  }
  return Status::Ok();
}

}  // namespace

int RunCsv(const std::vector<std::string>& args) {
  auto ca = ParseCommandArgs(args, kCsvUsage, {"channel", "output"}, {"help"}, 1, "one LOG");
  if (ca.exit_code) return *ca.exit_code;
  if (!ca.args.Has("channel")) return Fail("csv: give the channel (--channel NAME)", kExitUsage);
  const std::string path = ca.args.positional()[0], channel = ca.args.Get("channel");
  const std::string out_path = ca.args.Get("output");
  PALACE_TOOL_ASSIGN_OR_FAIL(const CsvPlan plan, PlanCsv(path, channel), kExitFailure);
  std::ofstream file;
  if (!out_path.empty()) {
    file.open(out_path, std::ios::binary);
    if (!file) return Fail(out_path + ": cannot write");
  }
  std::ostream& out = out_path.empty() ? std::cout : file;
  PALACE_TOOL_CHECK(WriteCsv(path, channel, plan, out), kExitFailure);
  out.flush();
  if (!out) return Fail((out_path.empty() ? "stdout" : out_path) + ": write failed");
  return plan.damaged || plan.undecodable > 0 ? kExitFailure : kExitOk;
}

namespace {

struct ImagesOptions {
  std::string log, dir, channel = "PALACE_STEREO_IMAGES";
  long every = 1;
  TimeWindow window;
  bool quiet = false;
};

// nullopt: go on; else the exit status (--help answered, or a bad command line).
std::optional<int> ParseImagesOptions(const std::vector<std::string>& args, ImagesOptions* o) {
  auto ca = ParseCommandArgs(args, kImagesUsage, {"output", "channel", "every", "from", "to"},
                             {"help", "quiet"}, 1, "one LOG");
  if (ca.exit_code) return ca.exit_code;
  o->log = ca.args.positional()[0];
  o->dir = ca.args.Get("output");
  if (o->dir.empty()) return Fail("images: give the folder (-o DIR)", kExitUsage);
  if (ca.args.Has("channel")) o->channel = ca.args.Get("channel");
  auto every = ca.args.Number("every", 1, 1, 1e9);
  if (!every) return Fail(every.error(), kExitUsage);
  if (*every != static_cast<double>(static_cast<long>(*every)))
    return Fail("--every must be a whole number, got " + ca.args.Get("every"), kExitUsage);
  o->every = static_cast<long>(*every);
  PALACE_TOOL_ASSIGN_OR_FAIL(o->window, ParseTimeWindow(ca.args), kExitUsage);
  o->quiet = ca.args.Has("quiet");
  return std::nullopt;
}

const char* EncodingName(std::int8_t encoding) {
  switch (encoding) {
    case palace::stereo_image_pair_t::ENCODING_GRAY8:
      return "gray8";
    case palace::stereo_image_pair_t::ENCODING_PNG:
      return "png";
    default:
      return "jpeg";
  }
}

// The pair's file names' start: its seq, or seq_index where the seq came before.
std::string PairName(const palace::stereo_image_pair_t& m, long index,
                     std::set<std::string>* used) {
  char text[48];
  std::snprintf(text, sizeof text, "%08lld", static_cast<long long>(m.seq));
  std::string name = text;
  if (!used->insert(name).second) name += "_" + std::to_string(index);
  used->insert(name);
  return name;
}

}  // namespace

int RunImages(const std::vector<std::string>& args) {
  ImagesOptions o;
  if (const auto code = ParseImagesOptions(args, &o)) return *code;
  PALACE_TOOL_ASSIGN_OR_FAIL(auto reader, EventLogReader::Open(o.log), kExitFailure);
  std::error_code ec;
  std::filesystem::create_directories(o.dir, ec);
  if (!std::filesystem::is_directory(o.dir))
    return Fail(o.dir + ": cannot make the folder" + (ec ? " (" + ec.message() + ")" : ""));
  std::string csv = "index,seq,utime,log_time_s,width,height,encoding,left_file,right_file\n";
  UndecodableReport report(o.log);
  std::set<std::string> used;
  palace::stereo_image_pair_t m;
  cv::Mat left, right;
  LogEvent e;
  long events = 0, index = -1, in_window = 0, written = 0;
  std::int64_t start = 0;
  while (reader.Next(&e)) {
    if (events++ == 0) start = e.utime;
    if (e.channel != o.channel) continue;
    ++index;
    if (!o.window.Contains(e.utime - start) || in_window++ % o.every != 0) continue;
    if (const auto fingerprint = Fingerprint(e.data);
        fingerprint != palace::stereo_image_pair_t::getHash()) {
      report.Add(e, "not a stereo_image_pair_t (fingerprint " +
                        (fingerprint ? FingerprintHex(*fingerprint) : std::string("none")) + ")");
      continue;
    }
    Status st = DecodeStereoPairMessage(e.data, &m);
    if (st) st = bus::DecodeStereoPair(m, &left, &right);
    if (!st) {
      report.Add(e, "not a stereo pair: " + st.error().message);
      continue;
    }
    const std::string name = PairName(m, index, &used);
    const std::string l = name + "_left.png", r = name + "_right.png";
    const std::filesystem::path dir(o.dir);
    PALACE_TOOL_CHECK(io::WriteImage((dir / l).string(), left), kExitFailure);
    PALACE_TOOL_CHECK(io::WriteImage((dir / r).string(), right), kExitFailure);
    char row[160];
    std::snprintf(row, sizeof row, "%ld,%lld,%lld,%.6f,%d,%d,%s,", index,
                  static_cast<long long>(m.seq), static_cast<long long>(m.utime),
                  SinceStartS(e.utime, start), m.width, m.height, EncodingName(m.encoding));
    csv += row + l + "," + r + "\n";
    if (++written % 100 == 0 && !o.quiet)
      Warn("images: " + std::to_string(written) + " pairs written, at " +
           std::to_string(SinceStartS(e.utime, start)) + " s");
  }
  report.Finish();
  PALACE_TOOL_CHECK(WriteTextFile(std::filesystem::path(o.dir) / "images.csv", csv), kExitFailure);
  const bool damaged = ReportDamage(reader);
  if (index < 0) return Fail(o.log + ": no channel " + o.channel);
  if (!o.quiet)
    Warn("images: wrote " + std::to_string(written) + " pairs to " + o.dir +
         (report.count() ? " (" + std::to_string(report.count()) + " did not decode)" : ""));
  return damaged || report.count() > 0 ? kExitFailure : kExitOk;
}

}  // namespace palace::tools::log
