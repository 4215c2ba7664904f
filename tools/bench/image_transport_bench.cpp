// palace_bench_image_transport: stereo pairs over LCM udpm, as palace_camera → palace_mission
// will send them (docs/messages.md, "Images and loss"): per encoding (gray8, PNG, JPEG) the
// frames lost, the latency, the bytes per frame and the encode and decode times.
//
// The frames are real renderings: `--frames` stereo pairs of the bundled parking lot from 20 m,
// the rig moving north 1 m a frame, rendered once before anything is sent (read noise 2 DN, as
// palace_bench_render). A publisher thread with its own lcm::LCM sends them in turn at
// `--rate-hz` for `--duration-s` on PALACE_STEREO_IMAGES; a subscriber thread with its own
// lcm::LCM receives and decodes them. Both in one process, so one clock (CLOCK_MONOTONIC):
//   latency  from just before lcm.publish (after encoding) to the subscriber's handler
//            (before decoding), kept in a table by seq: utime stays the exposure time;
//   lost     sent − distinct seqs received, 1 s after the last publish;
//   error    the largest |decoded − sent| over every pixel received (0 for gray8 and PNG).
// udpm runs only in a loopback-only network namespace (scripts/bench-image-transport.sh);
// the bench refuses to open a socket anywhere else.
//
// Exit status: 0; 1 when a run fails (no frame arrived, a frame did not decode, a lossless
// frame differs from the one sent, loss above --max-loss-fraction, or set-up failed); 2 for
// usage errors.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <future>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "build_info.hpp"
#include "cli.hpp"
#include "palace/bus/image_codec.hpp"
#include "palace/bus/network_check.hpp"
#include "palace/core/data_dir.hpp"
#include "palace/core/time.hpp"
#include "palace/msgs/lcm_url.hpp"
#include "palace/sim/stereo_renderer.hpp"
#include "palace/stereo_image_pair_t.hpp"

namespace {

using namespace palace;
using json = nlohmann::json;
using bus::ImageEncoding;

constexpr const char* kChannel = "PALACE_STEREO_IMAGES";
constexpr TimeUs kDrainUs = 1'000'000;  // how long the subscriber waits after the last publish

struct Options {
  double rate_hz = 10;
  double duration_s = 60;
  std::string url{msgs::kLocalUdpmUrl};
  std::vector<ImageEncoding> encodings{ImageEncoding::kGray8, ImageEncoding::kPng,
                                       ImageEncoding::kJpeg};
  int jpeg_quality = 90;
  int frames = 30;
  double max_loss_fraction = -1;  // < 0: not checked
  double progress_s = 5;
  std::string json_path;
};

struct Frames {
  std::vector<cv::Mat> left, right;
  std::string gl_renderer;
  double render_ms_mean = 0;
};

// What one encoding's run measured.
struct Run {
  ImageEncoding encoding = ImageEncoding::kGray8;
  int frames_sent = 0, frames_received = 0, publish_errors = 0, publish_overruns = 0;
  int decode_errors = 0, stray_messages = 0;
  std::string first_decode_error, setup_error;
  std::vector<double> latency_ms, encode_ms, decode_ms;
  double bytes_sum = 0, payload_bytes_sum = 0;
  double max_abs_diff = 0;
};

std::string Usage() {
  return std::string(
             "usage: palace_bench_image_transport [--encoding gray8|png|jpeg|all] [--rate-hz R]\n"
             "         [--duration-s S] [--jpeg-quality Q] [--frames N] [--lcm URL]\n"
             "         [--max-loss-fraction F] [--progress-s S] [--json FILE] [--version]\n"
             "Stereo pairs over LCM udpm in one process (publisher and subscriber threads):\n"
             "frames lost, latency, bytes per frame, encode and decode times per encoding.\n"
             "  --encoding       one encoding, or all in turn (default all)\n"
             "  --rate-hz        pairs per second (default 10)\n"
             "  --duration-s     seconds per encoding (default 60)\n"
             "  --jpeg-quality   1 ... 100 (default 90)\n"
             "  --frames         rendered pairs, sent in turn (default 30)\n"
             "  --lcm            LCM URL (default ") +
         std::string(msgs::kLocalUdpmUrl) +
         ")\n"
         "  --max-loss-fraction  exit 1 when more frames are lost (default: not checked)\n"
         "  --json           write the results as JSON\n"
         "udpm must stay on this machine: run it in a loopback-only network namespace,\n"
         "  scripts/bench-image-transport.sh [BENCH] [options]\n"
         "(unshare -n sh -c 'ip link set lo up && ip route add 224.0.0.0/4 dev lo && ...')\n";
}

// Parses the command line (the shared parser, cli.hpp); an exit code when the run stops here.
std::optional<int> ParseOptions(int argc, char** argv, Options* o) {
  const std::string usage = Usage();
  auto tool_args =
      tools::ParseToolArgs(argc, argv, usage.c_str(),
                           {"encoding", "rate-hz", "duration-s", "jpeg-quality", "frames", "lcm",
                            "max-loss-fraction", "progress-s", "json"},
                           {"help"});
  if (tool_args.exit_code) return tool_args.exit_code;
  const tools::CliArgs& args = tool_args.args;
  auto fail = [](const std::string& what) {
    return tools::Fail(what + " (--help)", tools::kExitUsage);
  };
  // A number in [lo, hi] when the option is given (*value unchanged when it is not).
  auto number = [&args](const char* name, double lo, double hi, double* value) {
    if (!args.Has(name)) return true;
    const std::string text = args.Get(name);
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0' || !(v >= lo && v <= hi)) return false;
    *value = v;
    return true;
  };
  if (args.Has("encoding") && args.Get("encoding") != "all") {
    const auto e = bus::ParseImageEncoding(args.Get("encoding"));
    if (!e) return fail(e.error().message + " (or all)");
    o->encodings = {*e};
  }
  if (!number("rate-hz", 0.1, 1000, &o->rate_hz)) return fail("--rate-hz must be 0.1 ... 1000");
  if (!number("duration-s", 0.1, 3600, &o->duration_s))
    return fail("--duration-s must be 0.1 ... 3600");
  double quality = o->jpeg_quality, frames = o->frames;
  if (!number("jpeg-quality", 1, 100, &quality) || quality != std::floor(quality))
    return fail("--jpeg-quality must be an integer 1 ... 100");
  o->jpeg_quality = static_cast<int>(quality);
  if (!number("frames", 1, 1000, &frames) || frames != std::floor(frames))
    return fail("--frames must be an integer 1 ... 1000");
  o->frames = static_cast<int>(frames);
  o->url = args.Get("lcm", o->url);
  if (!number("max-loss-fraction", 0, 1, &o->max_loss_fraction))
    return fail("--max-loss-fraction must be 0 ... 1");
  if (!number("progress-s", 0.5, 3600, &o->progress_s))
    return fail("--progress-s must be 0.5 ... 3600");
  o->json_path = args.Get("json");
  return std::nullopt;
}

Expected<Frames> RenderFrames(int count) {
  auto data = DataDir();
  if (!data) return data.error();
  auto world = sim::ReadWorld((*data / "worlds" / "parking_lot.yaml").string());
  if (!world) return world.error();
  sim::StereoRenderer::Options options;
  options.sensor.noise_sigma_dn = 2.0;
  auto renderer = sim::StereoRenderer::Create(*world, sim::DefaultStereoRig(), options);
  if (!renderer) return renderer.error();
  Frames frames;
  frames.gl_renderer = (*renderer)->gl_renderer();
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < count; ++i) {
    // 20 m up, south of the lot's centre, moving north over the cars.
    sim::VehiclePose pose;
    pose.p_inertial_m = Eigen::Vector3d(-28.0 + i, 0, -20);
    PALACE_RETURN_IF_ERROR(sim::ValidatePoseOverWorld(pose, *world));
    auto frame = (*renderer)->Render(pose, static_cast<std::uint64_t>(i));
    if (!frame) return frame.error();
    frames.left.push_back(frame->left.grey_u8.clone());
    frames.right.push_back(frame->right.grey_u8.clone());
  }
  frames.render_ms_mean = MsSince(t0) / count;
  return frames;
}

// The subscriber's handler, called on the subscriber thread by handleTimeout.
class Receiver {
 public:
  Receiver(const Frames& frames, Run* run, const std::vector<std::atomic<TimeUs>>& publish_us)
      : m_frames(frames), m_run(run), m_publish_us(publish_us), m_seen(publish_us.size(), false) {}

  void Handle(const lcm::ReceiveBuffer*, const std::string&, const stereo_image_pair_t* msg) {
    const TimeUs received_us = MonotonicNowUs();
    const bool known_seq =
        msg->seq >= 0 && msg->seq < static_cast<std::int64_t>(m_seen.size()) && !m_seen[msg->seq];
    const TimeUs sent_us =
        known_seq ? m_publish_us[msg->seq].load(std::memory_order_acquire) : TimeUs{0};
    // Another run's frame still in flight, a duplicate, or nothing we sent.
    if (sent_us == 0 || msg->encoding != EncodingValue(m_run->encoding)) {
      ++m_run->stray_messages;
      return;
    }
    m_seen[msg->seq] = true;
    m_run->latency_ms.push_back(static_cast<double>(received_us - sent_us) / 1000.0);
    const auto t0 = std::chrono::steady_clock::now();
    const Status st = bus::DecodeStereoPair(*msg, &m_left, &m_right);
    m_run->decode_ms.push_back(MsSince(t0));
    if (!st) {
      if (m_run->decode_errors++ == 0) m_run->first_decode_error = st.error().message;
    } else {
      const std::size_t k = static_cast<std::size_t>(msg->seq) % m_frames.left.size();
      m_run->max_abs_diff =
          std::max({m_run->max_abs_diff, cv::norm(m_left, m_frames.left[k], cv::NORM_INF),
                    cv::norm(m_right, m_frames.right[k], cv::NORM_INF)});
    }
    m_received.fetch_add(1, std::memory_order_relaxed);
  }

  int received() const { return m_received.load(std::memory_order_relaxed); }

  static std::int8_t EncodingValue(ImageEncoding e) {
    return e == ImageEncoding::kGray8 ? stereo_image_pair_t::ENCODING_GRAY8
           : e == ImageEncoding::kPng ? stereo_image_pair_t::ENCODING_PNG
                                      : stereo_image_pair_t::ENCODING_JPEG;
  }

 private:
  const Frames& m_frames;
  Run* m_run;
  const std::vector<std::atomic<TimeUs>>& m_publish_us;
  std::vector<bool> m_seen;
  std::atomic<int> m_received{0};
  cv::Mat m_left, m_right;  // decoded into the same buffers every frame
};

// Progress for long runs, from the main thread (the two others keep to their schedules), every
// progress_s until the publisher is done.
void PrintProgressWhilePublishing(ImageEncoding encoding, double progress_s, int total,
                                  const std::atomic<bool>& publisher_done,
                                  const std::atomic<int>& sent, const Receiver& receiver) {
  const auto t0 = std::chrono::steady_clock::now();
  double next_progress_s = progress_s;
  while (!publisher_done.load()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const double elapsed_s = MsSince(t0) / 1000;
    if (elapsed_s >= next_progress_s) {
      std::printf("  %-5s %5.0f s: %d of %d sent, %d received\n", bus::ImageEncodingName(encoding),
                  elapsed_s, sent.load(), total, receiver.received());
      std::fflush(stdout);
      next_progress_s += progress_s;
    }
  }
}

Run RunEncoding(const Frames& frames, ImageEncoding encoding, const Options& o) {
  Run run;
  run.encoding = encoding;
  const int total = std::max(1, static_cast<int>(std::lround(o.rate_hz * o.duration_s)));
  const auto period_us = static_cast<TimeUs>(1e6 / o.rate_hz);
  std::vector<std::atomic<TimeUs>> publish_us(static_cast<std::size_t>(total));  // 0: not sent
  Receiver receiver(frames, &run, publish_us);
  std::atomic<int> sent{0};
  std::atomic<bool> publisher_done{false};
  std::string subscriber_error, publisher_error;  // each written by its own thread
  std::atomic<TimeUs> last_publish_us{0};
  std::promise<std::string> subscribed;
  auto subscribed_result = subscribed.get_future();

  std::thread subscriber([&] {
    lcm::LCM lcm(o.url);
    if (!lcm.good()) {
      subscribed.set_value("lcm::LCM(" + o.url + ") failed: is 224.0.0.0/4 routed to lo?");
      return;
    }
    lcm.subscribe(kChannel, &Receiver::Handle, &receiver);
    subscribed.set_value("");
    // Bounded waits only: a lost frame must never hang the bench.
    while (true) {
      if (publisher_done.load() && (receiver.received() >= sent.load() ||
                                    MonotonicNowUs() - last_publish_us.load() > kDrainUs))
        break;
      if (lcm.handleTimeout(100) < 0) {
        subscriber_error = "subscriber: lcm.handleTimeout failed";
        break;
      }
    }
  });
  if (std::string e = subscribed_result.get(); !e.empty()) {
    subscriber.join();
    run.setup_error = "subscriber: " + e;
    return run;
  }

  std::thread publisher([&] {
    lcm::LCM lcm(o.url);
    if (!lcm.good()) {
      publisher_error = "publisher: lcm::LCM(" + o.url + ") failed";
      publisher_done = true;
      return;
    }
    stereo_image_pair_t msg;
    msg.left_camera_id = "sim/left";
    msg.right_camera_id = "sim/right";
    const TimeUs start_us = MonotonicNowUs() + 100'000;
    for (int i = 0; i < total; ++i) {
      const TimeUs tick_us = start_us + i * period_us;
      const TimeUs wait_us = tick_us - MonotonicNowUs();
      if (wait_us > 0)
        std::this_thread::sleep_for(std::chrono::microseconds(wait_us));
      else if (wait_us < -period_us)
        ++run.publish_overruns;  // more than a period late: encoding or sending too slow
      const std::size_t k = static_cast<std::size_t>(i) % frames.left.size();
      msg.utime = tick_us;  // the exposure: the frame's place in the camera's schedule
      msg.seq = i;
      const auto t0 = std::chrono::steady_clock::now();
      const Status st =
          bus::EncodeStereoPair(frames.left[k], frames.right[k], encoding, o.jpeg_quality, &msg);
      run.encode_ms.push_back(MsSince(t0));
      if (!st) {
        publisher_error = "publisher: " + st.error().message;
        break;
      }
      run.bytes_sum += msg.getEncodedSize();
      run.payload_bytes_sum += msg.left_size + msg.right_size;
      const TimeUs now_us = MonotonicNowUs();
      publish_us[static_cast<std::size_t>(i)].store(now_us, std::memory_order_release);
      last_publish_us = now_us;
      if (lcm.publish(kChannel, &msg) != 0) ++run.publish_errors;
      sent = i + 1;
    }
    last_publish_us = MonotonicNowUs();
    publisher_done = true;
  });

  PrintProgressWhilePublishing(encoding, o.progress_s, total, publisher_done, sent, receiver);
  publisher.join();
  subscriber.join();
  run.setup_error = !publisher_error.empty() ? publisher_error : subscriber_error;
  run.frames_sent = sent.load() - run.publish_errors;
  run.frames_received = receiver.received();
  return run;
}

double Mean(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v)
    sum += x;
  return v.empty() ? 0 : sum / static_cast<double>(v.size());
}

// Nearest-rank percentile (p in 0 … 100) of an unsorted copy.
double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(p / 100 * static_cast<double>(v.size())));
  return v[std::clamp<std::size_t>(rank, 1, v.size()) - 1];
}

double LossFraction(const Run& r) {
  return r.frames_sent > 0 ? 1.0 - static_cast<double>(r.frames_received) / r.frames_sent : 1.0;
}

// Why a run fails, or "".
std::string Failure(const Run& r, const Options& o) {
  if (!r.setup_error.empty()) return r.setup_error;
  if (r.frames_received == 0) return "no frame arrived";
  if (r.decode_errors > 0)
    return std::to_string(r.decode_errors) + " frame(s) did not decode: " + r.first_decode_error;
  if (r.encoding != ImageEncoding::kJpeg && r.max_abs_diff != 0)
    return "a lossless frame differs from the one sent (max |diff| " +
           std::to_string(static_cast<int>(r.max_abs_diff)) + " DN)";
  if (o.max_loss_fraction >= 0 && LossFraction(r) > o.max_loss_fraction)
    return "lost " + std::to_string(r.frames_sent - r.frames_received) + " of " +
           std::to_string(r.frames_sent) + " frames, above --max-loss-fraction";
  return "";
}

std::string CpuModel() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0 && line.find(':') != std::string::npos)
      return line.substr(line.find(':') + 2);
  return "unknown";
}

json RunJson(const Run& r, const std::string& failure) {
  const double n = std::max(1, r.frames_sent);
  return {{"frames_sent", r.frames_sent},
          {"frames_received", r.frames_received},
          {"frames_lost", r.frames_sent - r.frames_received},
          {"loss_fraction", LossFraction(r)},
          {"latency_ms",
           {{"p50", Percentile(r.latency_ms, 50)},
            {"p99", Percentile(r.latency_ms, 99)},
            {"max", Percentile(r.latency_ms, 100)}}},
          {"bytes_per_frame_mean", r.bytes_sum / n},
          {"payload_bytes_per_frame_mean", r.payload_bytes_sum / n},
          {"encode_ms_mean", Mean(r.encode_ms)},
          {"decode_ms_mean", Mean(r.decode_ms)},
          {"max_abs_diff", r.max_abs_diff},
          {"decode_errors", r.decode_errors},
          {"publish_errors", r.publish_errors},
          {"publish_overruns", r.publish_overruns},
          {"stray_messages", r.stray_messages},
          {"failure", failure}};
}

int Main(int argc, char** argv) {
  Options o;
  if (const std::optional<int> stop = ParseOptions(argc, argv, &o)) return *stop;
  if (const std::string problem = msgs::LcmUrlProblem(o.url); !problem.empty())
    return tools::Fail(problem, tools::kExitUsage);
  if (o.url.rfind("udpm://", 0) == 0) {
    if (const Status st = bus::RequireLoopbackOnlyNetwork(); !st)
      return tools::Fail(st.error().message +
                         "\n  run it as: scripts/bench-image-transport.sh [BENCH] [options]");
  }
  std::printf("rendering %d stereo pairs of the parking lot...\n", o.frames);
  std::fflush(stdout);
  PALACE_TOOL_ASSIGN_OR_FAIL(const Frames frames, RenderFrames(o.frames), tools::kExitFailure);
  std::printf("%d pairs of %dx%d, %.0f ms each (%s); %g Hz for %g s per encoding on %s\n", o.frames,
              frames.left[0].cols, frames.left[0].rows, frames.render_ms_mean,
              frames.gl_renderer.c_str(), o.rate_hz, o.duration_s, o.url.c_str());
  std::fflush(stdout);

  std::vector<Run> runs;
  for (const ImageEncoding e : o.encodings)
    runs.push_back(RunEncoding(frames, e, o));

  std::printf("\n%-8s %6s %6s %5s %7s %12s %8s %8s %8s %8s %8s %8s\n", "encoding", "sent", "recv",
              "lost", "loss", "bytes/frame", "lat p50", "lat p99", "lat max", "enc ms", "dec ms",
              "max|err|");
  json report = {{"bench", "palace_bench_image_transport"},
                 {"version", tools::BuildVersion()},
                 {"machine",
                  {{"cores", std::thread::hardware_concurrency()},
                   {"cpu", CpuModel()},
                   {"gl_renderer", frames.gl_renderer}}},
                 {"url", o.url},
                 {"channel", kChannel},
                 {"rate_hz", o.rate_hz},
                 {"duration_s", o.duration_s},
                 {"jpeg_quality", o.jpeg_quality},
                 {"frames_rendered", o.frames},
                 {"width", frames.left[0].cols},
                 {"height", frames.left[0].rows}};
  int status = 0;
  for (const Run& r : runs) {
    std::printf("%-8s %6d %6d %5d %6.2f%% %12.0f %8.2f %8.2f %8.2f %8.2f %8.2f %8.0f\n",
                bus::ImageEncodingName(r.encoding), r.frames_sent, r.frames_received,
                r.frames_sent - r.frames_received, 100 * LossFraction(r),
                r.bytes_sum / std::max(1, r.frames_sent), Percentile(r.latency_ms, 50),
                Percentile(r.latency_ms, 99), Percentile(r.latency_ms, 100), Mean(r.encode_ms),
                Mean(r.decode_ms), r.max_abs_diff);
    const std::string failure = Failure(r, o);
    if (!failure.empty())
      status = tools::Fail(std::string(bus::ImageEncodingName(r.encoding)) + ": " + failure);
    report["encodings"][bus::ImageEncodingName(r.encoding)] = RunJson(r, failure);
  }
  std::printf("latency in ms (publish to subscriber's handler); bytes: the LCM message\n");
  if (!o.json_path.empty()) {
    std::ofstream out(o.json_path);
    out << report.dump(2) << "\n";
    if (!out) return tools::Fail("cannot write " + o.json_path);
  }
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  return palace::tools::RunTool("palace_bench_image_transport", argc, argv, Main);
}
