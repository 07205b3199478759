#pragma once

// The progress line of `roterr sweep`: a bar on a terminal, else a log line
// every 10 s, with the rate and the time left.

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include <spdlog/spdlog.h>

namespace roterr::cli {

/// The progress of a sweep's runs: Add() after each run, Finish() at the end.
class SweepProgress {
 public:
  SweepProgress(int64_t total, int64_t already, const std::string& mode)
      : total_(total), done_(already), start_done_(already), start_(std::chrono::steady_clock::now()) {
    bar_ = mode == "always" || (mode == "auto" && isatty(STDERR_FILENO) &&
                                spdlog::get_level() <= spdlog::level::info);
    quiet_ = mode == "never" || spdlog::get_level() > spdlog::level::info;
    last_ = start_;
  }
  void Add() {
    ++done_;
    const auto now = std::chrono::steady_clock::now();
    if (bar_) {
      if (now - last_ < std::chrono::milliseconds(100) && done_ < total_) return;
      Draw(now);
    } else if (!quiet_ && now - last_ >= std::chrono::seconds(10)) {
      spdlog::info("{} of {} runs ({})", done_, total_, Rate(now));
      last_ = now;
    }
  }
  void Finish() {
    if (bar_ && drawn_) std::fputc('\n', stderr);
  }

 private:
  std::string Rate(std::chrono::steady_clock::time_point now) const {
    const double s = std::chrono::duration<double>(now - start_).count();
    const double rate = s > 0 ? static_cast<double>(done_ - start_done_) / s : 0;
    const double eta = rate > 0 ? static_cast<double>(total_ - done_) / rate : NAN;
    char b[96];
    std::snprintf(b, sizeof b, "%.0f runs/s, ETA %s", rate,
                  std::isfinite(eta) ? (eta < 120 ? (std::to_string(static_cast<int>(eta)) + " s")
                                                  : (std::to_string(static_cast<int>(eta / 60)) +
                                                     " min"))
                                           .c_str()
                                     : "-");
    return b;
  }
  void Draw(std::chrono::steady_clock::time_point now) {
    constexpr int kWidth = 30;
    const double f = total_ > 0 ? static_cast<double>(done_) / static_cast<double>(total_) : 1;
    const int full = static_cast<int>(f * kWidth);
    std::string bar(full, '=');
    if (full < kWidth) bar += '>' + std::string(kWidth - full - 1, ' ');
    std::fprintf(stderr, "\r[%s] %lld/%lld runs  %s   ", bar.c_str(),
                 static_cast<long long>(done_), static_cast<long long>(total_),
                 Rate(now).c_str());
    std::fflush(stderr);
    drawn_ = true;
    last_ = now;
  }
  int64_t total_, done_, start_done_;
  std::chrono::steady_clock::time_point start_, last_;
  bool bar_ = false, quiet_ = false, drawn_ = false;
};


}  // namespace roterr::cli
