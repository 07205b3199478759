#include "roterr/tools/diagram_dirs.h"

#include <filesystem>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "roterr/framework/errors.h"

namespace roterr::cli {

std::string FindPaperDiagramDir() {
  std::vector<std::filesystem::path> candidates;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) candidates.push_back(exe.parent_path() / ROTERR_BIN_TO_DATA_DIR / "paper");
  candidates.push_back(std::filesystem::path(ROTERR_SOURCE_DIR) / "diagrams" / "paper");
  std::vector<std::string> tried;
  for (const auto& p : candidates) {
    if (std::filesystem::is_regular_file(p / "exp1_direction_change.json", ec))
      return p.lexically_normal().string();
    tried.push_back("'" + p.lexically_normal().string() + "'");
  }
  throw std::runtime_error("cannot find the paper's diagram files; looked in " +
                           JoinNames(tried));
}

}  // namespace roterr::cli
