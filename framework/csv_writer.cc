#include "framework/csv_writer.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include "framework/errors.h"

namespace roterr {

std::string FormatFull(double x) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", x);
  return buf;
}

void WriteFileAtomically(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw InputError("cannot write '" + path + "': " + std::strerror(errno));
    out << content;
    out.flush();
    if (!out) {
      const std::string why = std::strerror(errno);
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
  for (const auto& c : logger.column_names()) s += "," + c;
  s += "\n";
  for (int i = 0; i < log.num_samples(); ++i) {
    s += FormatFull(log.times[i]);
    for (int k = 0; k < log.row_size; ++k) s += "," + FormatFull(log.at(i, k));
    s += "\n";
  }
  WriteFileAtomically(path, s);
}

void WriteCsv(const std::string& path, const std::vector<std::string>& header,
              const std::vector<std::vector<double>>& rows) {
  std::string s;
  for (size_t i = 0; i < header.size(); ++i) s += (i ? "," : "") + header[i];
  s += "\n";
  for (const auto& r : rows) {
    for (size_t i = 0; i < r.size(); ++i) s += (i ? "," : "") + FormatFull(r[i]);
    s += "\n";
  }
  WriteFileAtomically(path, s);
}

}  // namespace roterr
