// Ceres logs through glog: its solver's warnings ("Step failed to evaluate ...") mean nothing
// to a user of the tools, which report what went wrong themselves, and glog prints "Logging
// before InitGoogleLogging()" when nobody set it up. The calibration tools call this first.
#pragma once

namespace palace::tools {

// glog initialised with errors only, on stderr; OpenCV's logging off (io::SilenceOpenCvLogging).
void QuietLibraryLogging(const char* argv0);

}  // namespace palace::tools
