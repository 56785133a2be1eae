// Every output file is written under a temporary name and renamed into place, so a killed run
// never leaves a half-written file under a real name.
#pragma once
#include <functional>
#include <string>

namespace isph {

/// Calls `write(temporary_path)`, then renames the temporary file to `path`.
void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write);

/// Writes `text` to `path` atomically.
void write_text_atomically(const std::string& path, const std::string& text);

}  // namespace isph
