#include "roterr/framework/csv_writer.h"

#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "roterr/framework/errors.h"

namespace roterr {

void AppendFull(std::string& out, double x) {
  // std::to_chars with general format and precision 17 is defined to give
  // what printf's %.17g gives; it is several times faster, which matters
  // for logs of millions of numbers.
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof(buf), x,
                               std::chars_format::general, 17);
  out.append(buf, r.ptr);
}

std::string FormatFull(double x) {
  std::string s;
  AppendFull(s, x);
  return s;
}

namespace {

// The temporary files being written, for RemoveTemporaryFiles() to find
// from a signal handler: fixed slots (no allocation, no lock), each owned
// by one WriteFileAtomically call while `used` is true. A call that finds
// no free slot still writes its file, only unregistered.
struct TempSlot {
  std::atomic<bool> used{false};
  std::atomic<bool> ready{false};  // path complete
  char path[4096];
};
TempSlot g_temp_slots[64];
// Writes under way, and whether the program is being terminated: a write
// that starts after that never creates its file (see RemoveTemporaryFiles).
std::atomic<int> g_writes_in_flight{0};
std::atomic<bool> g_terminating{false};
thread_local TempSlot* t_own_slot = nullptr;
thread_local volatile std::sig_atomic_t t_writing = 0;

// One WriteFileAtomically call's part in the above.
class WriteInFlight {
 public:
  explicit WriteInFlight(const std::string& tmp) {
    // t_writing brackets the count, so a handler in this thread always
    // knows whether the count includes this thread's write.
    t_writing = 1;
    g_writes_in_flight.fetch_add(1);
    if (g_terminating.load()) {
      // The program is being terminated: never create the file, and wait
      // for the signal handler to end the process.
      g_writes_in_flight.fetch_sub(1);
      t_writing = 0;
      for (;;) ::pause();
    }
    if (tmp.size() >= sizeof(TempSlot::path)) return;
    for (TempSlot& s : g_temp_slots) {
      bool expected = false;
      if (!s.used.compare_exchange_strong(expected, true)) continue;
      std::memcpy(s.path, tmp.c_str(), tmp.size() + 1);
      s.ready.store(true);
      slot_ = &s;
      t_own_slot = &s;
      return;
    }
  }
  ~WriteInFlight() {
    if (slot_ != nullptr) {
      slot_->ready.store(false);
      slot_->used.store(false);
    }
    t_own_slot = nullptr;
    g_writes_in_flight.fetch_sub(1);
    t_writing = 0;
  }
  WriteInFlight(const WriteInFlight&) = delete;
  WriteInFlight& operator=(const WriteInFlight&) = delete;

 private:
  TempSlot* slot_ = nullptr;
};

}  // namespace

void RemoveTemporaryFiles() noexcept {
  g_terminating.store(true);
  // A write interrupted in this very thread cannot finish: drop its file.
  const bool self = t_writing != 0;
  if (self && t_own_slot != nullptr && t_own_slot->ready.load()) ::unlink(t_own_slot->path);
  // Let the writes of other threads finish (each then renames its file, so
  // nothing half-written stays), for at most 5 s.
  const timespec pause_1ms = {0, 1000000};
  for (int i = 0; i < 5000 && g_writes_in_flight.load() > (self ? 1 : 0); ++i)
    ::nanosleep(&pause_1ms, nullptr);
  // Whatever is still being written is removed.
  for (TempSlot& s : g_temp_slots)
    if (s.ready.load()) ::unlink(s.path);
}

namespace {
// Writes `content` to an existing file that is not a regular one (a
// terminal, a pipe, /dev/null) in place: renaming over it would replace the
// device node with a regular file.
void WriteInPlace(const std::string& path, const std::string& content) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) throw InputError("cannot write '" + path + "': " + std::strerror(errno));
  errno = 0;
  const bool wrote = std::fwrite(content.data(), 1, content.size(), f) == content.size() &&
                     std::fflush(f) == 0;
  const int write_errno = errno;
  const bool closed = std::fclose(f) == 0;
  if (!wrote || !closed)
    throw InputError("cannot write '" + path + "': " +
                     std::strerror(!wrote && write_errno ? write_errno : errno ? errno : EIO));
}
}  // namespace

std::string ReadFileBounded(const std::string& path, size_t max_bytes, std::string* text) {
  text->clear();
  const bool stdin_input = path == "-";
  std::error_code ec;
  if (!stdin_input && std::filesystem::is_directory(path, ec)) return "is a folder";
  std::ifstream file;
  if (!stdin_input) {
    file.open(path, std::ios::binary);
    if (!file) return std::string("cannot open: ") + std::strerror(errno);
  }
  std::istream& in = stdin_input ? std::cin : file;
  char buffer[65536];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    text->append(buffer, static_cast<size_t>(in.gcount()));
    if (text->size() > max_bytes) {
      text->clear();
      return "has more than " + std::to_string(max_bytes) + " bytes (" +
             std::to_string(max_bytes >> 20) + " MiB)";
    }
  }
  if (in.bad()) return std::string("cannot read: ") + std::strerror(errno);
  return "";
}

void WriteFileAtomically(const std::string& path, const std::string& content) {
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    if (S_ISDIR(st.st_mode))
      throw InputError("cannot write '" + path + "': it is a folder; give a file name");
    WriteInPlace(path, content);
    return;
  }
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const WriteInFlight in_flight(tmp);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw InputError("cannot write '" + path + "': " + std::strerror(errno));
    out << content;
    out.flush();
    if (out) out.close();  // a close can fail too (a full disk on NFS)
    if (!out) {
      const std::string why = std::strerror(errno ? errno : EIO);
      std::remove(tmp.c_str());
      throw InputError("cannot write '" + path + "': " + why);
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw InputError("cannot write '" + path + "': " + why);
  }
}

void WriteLogCsv(const std::string& path, const Logger& logger,
                 const LogData& log) {
  std::string s = "time";
  // ~24 characters per number at 17 digits.
  s.reserve(static_cast<size_t>(log.num_samples()) * (log.row_size + 1) * 24);
  for (const auto& c : logger.column_names()) s += "," + c;
  s += "\n";
  for (int i = 0; i < log.num_samples(); ++i) {
    AppendFull(s, log.times[i]);
    for (int k = 0; k < log.row_size; ++k) {
      s += ',';
      AppendFull(s, log.at(i, k));
    }
    s += '\n';
  }
  WriteFileAtomically(path, s);
}

void WriteCsv(const std::string& path, const std::vector<std::string>& header,
              const std::vector<std::vector<double>>& rows) {
  std::string s;
  s.reserve(rows.size() * header.size() * 24);
  for (size_t i = 0; i < header.size(); ++i) s += (i ? "," : "") + header[i];
  s += "\n";
  for (const auto& r : rows) {
    for (size_t i = 0; i < r.size(); ++i) {
      if (i > 0) s += ',';
      AppendFull(s, r[i]);
    }
    s += '\n';
  }
  WriteFileAtomically(path, s);
}

}  // namespace roterr
