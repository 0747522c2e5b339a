#include "remedi/sweep/files.hpp"

#include <fstream>
#include <stdexcept>

namespace remedi::sweep {

namespace fs = std::filesystem;

nlohmann::json readJsonFile(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return nullptr;
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception&) {
    return nullptr;
  }
}

void writeTextFile(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc | std::ios::binary);
    out << text;
    out.flush();
    if (!out) {
      throw std::runtime_error(path.string() + ": expected a writable file, got a write error");
    }
  }
  fs::rename(tmp, path);
}

}  // namespace remedi::sweep
