// The sweep folder's small JSON and text files (status.json, sweep.csv, sweep.json, ...).
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace remedi::sweep {

/// The JSON in `path`; null when the file is missing or does not parse (a run that has not
/// written it yet, or one that died while writing it).
nlohmann::json readJsonFile(const std::filesystem::path& path);

/// Writes `text` to `path` through `path.tmp` and a rename, so a reader never sees half a
/// file. Throws std::runtime_error naming the file on a write error.
void writeTextFile(const std::filesystem::path& path, const std::string& text);

}  // namespace remedi::sweep
