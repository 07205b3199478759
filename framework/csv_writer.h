#pragma once

#include <string>
#include <vector>

#include "roterr/framework/primitives/logger.h"

namespace roterr {

/// Writes `content` to `path` through a temporary file in the same folder
/// and a rename, so a reader never sees half a file. An existing path that
/// is not a regular file (a device such as /dev/null or /dev/stdout, a
/// pipe) is written in place instead, never replaced; a folder is refused.
/// Every write and the close are checked: throws InputError naming the path
/// and the system's reason when one fails.
void WriteFileAtomically(const std::string& path, const std::string& content);

/// Reads all of `path` ("-": standard input) into *text if it has at most
/// `max_bytes`, reading no further than that, so an endless stream in a
/// file's place (a pipe, /dev/zero) is stopped. Returns "" on success, else
/// why not, for the caller's message: "is a folder", "cannot open: <the
/// system's reason>", "has more than <max_bytes> bytes", "cannot read: ...".
std::string ReadFileBounded(const std::string& path, size_t max_bytes, std::string* text);

/// For a program's SIGINT/SIGTERM handler, so that an interrupted run
/// leaves no half-written `*.tmp.<pid>` file behind: from now on no
/// WriteFileAtomically creates a file (a call that starts waits to be
/// ended with the process); the writes of other threads under way may
/// finish and rename their files (for at most 5 s); then every temporary
/// file still registered, and the one of a write this thread was in, is
/// removed. Async-signal-safe (atomics, nanosleep, unlink); the caller
/// must end the process afterwards.
void RemoveTemporaryFiles() noexcept;

/// A number with 17 significant digits, as printf's "%.17g" writes it
/// (round-trips exactly).
std::string FormatFull(double x);

/// Appends FormatFull(x) to `out` without a temporary string.
void AppendFull(std::string& out, double x);

/// Writes a log as CSV: a header `time,<logger.column_names()>`, then one
/// row per sample at full precision. Atomic (see WriteFileAtomically).
void WriteLogCsv(const std::string& path, const Logger& logger,
                 const LogData& log);

/// Writes any table as CSV, atomically.
void WriteCsv(const std::string& path, const std::vector<std::string>& header,
              const std::vector<std::vector<double>>& rows);

}  // namespace roterr
