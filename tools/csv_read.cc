#include "roterr/tools/csv_read.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "roterr/framework/errors.h"

namespace roterr::cli {

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cells.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cells.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      cells.emplace_back();
    } else if (c != '\n' && c != '\r') {
      cells.back() += c;
    }
  }
  return cells;
}

double CsvNumber(const std::string& cell, const std::string& where) {
  if (cell.empty()) return NAN;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(cell.c_str(), &end);
  // Out of range reads as +-inf or a denormal: the file holds a number
  // anyway, so only text that is not one is refused.
  if (end == cell.c_str() || *end != '\0')
    throw InputError(where + ": '" + cell + "' is not a number");
  return v;
}

}  // namespace roterr::cli
