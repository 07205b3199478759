#include "roterr/tools/cli_common.h"

#include <filesystem>
#include <system_error>
#include <thread>

#include "roterr/framework/errors.h"

namespace roterr::cli {

void EnsureDirectory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw InputError("cannot create output folder '" + dir + "': " +
                     (ec ? ec.message() : "a file of that name exists"));
}

int CoreCount() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

}  // namespace roterr::cli
