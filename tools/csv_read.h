#pragma once

// Reading the CSV files roterr writes (sweep tables, run logs): the one
// splitter and the one number parser of the tool.

#include <string>
#include <vector>

namespace roterr::cli {

/// The cells of one CSV line: commas separate cells, a quoted cell may hold
/// commas and doubled quotes (""), and a line ending (\n, \r\n) is dropped.
std::vector<std::string> SplitCsvLine(const std::string& line);

/// A cell's number: empty is NaN (a measure with no value), and anything
/// else must be a whole number text (strtod reads all of it), else
/// InputError naming `where` (file:line, column) and the cell.
double CsvNumber(const std::string& cell, const std::string& where);

}  // namespace roterr::cli
