// Fortran-namelist-style input: `&group`, `key = value`, `/`, `!` comments, quoted strings,
// logicals .true./.false. The parser only splits text into entries with their source line;
// typing and validation against the key table happen in parameters.cpp.
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

namespace isph {

/// An input error that names where it happened: file (or "command line"), line, key.
class InputError : public std::runtime_error {
public:
  InputError(std::string source, int line, std::string key, const std::string& message);
  const std::string source, key;
  const int line;
};

/// One `key = value` as written: the value's raw text and whether it was quoted.
struct NamelistEntry {
  std::string group, key, value;
  bool quoted = false;
  std::string source;
  int line = 0;
};

/// A group header as written, so an unknown group can be reported at its line.
struct NamelistGroup {
  std::string name, source;
  int line = 0;
};

struct Namelist {
  std::vector<NamelistGroup> groups;
  std::vector<NamelistEntry> entries;
};

/// Parses namelist text; `source` names it in error messages. Throws InputError.
Namelist parse_namelist(const std::string& text, const std::string& source);

/// Reads and parses a file. Throws InputError if it cannot be read or parsed.
Namelist read_namelist_file(const std::string& path);

/// Parses a command-line override `group.key=value` (argument number `position`).
NamelistEntry parse_override(const std::string& argument, int position);

}  // namespace isph
