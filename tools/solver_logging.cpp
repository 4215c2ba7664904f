#include "solver_logging.hpp"

#include <glog/logging.h>

#include "palace/io/image_file.hpp"

namespace palace::tools {

void QuietLibraryLogging(const char* argv0) {
  FLAGS_logtostderr = true;
  FLAGS_minloglevel = google::GLOG_ERROR;
  google::InitGoogleLogging(argv0);
  io::SilenceOpenCvLogging();
}

}  // namespace palace::tools
