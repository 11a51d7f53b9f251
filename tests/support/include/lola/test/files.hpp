// Files for tests: a temporary directory that cleans up after itself, reading a whole file.
#pragma once

#include <optional>
#include <set>
#include <string>
#include <vector>

namespace lola::test {

// A fresh directory under $TMPDIR (or /tmp), removed with its content on destruction unless
// keep() was called (a failing test keeps its files for the post-mortem) or LOLA_TEST_KEEP=1.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  void keep() { keep_ = true; }

 private:
  std::string path_;
  bool keep_ = false;
};

// The content of a file; nullopt if it cannot be read.
std::optional<std::string> read_file(const std::string& path);

// The fields of one line of a CSV file (or of a list inside a field): every `separator`
// ends a field, so "a,,b," has four fields and "" one.
std::vector<std::string> split_fields(const std::string& line, char separator = ',');

// The names of the entries of a directory that start with `prefix` (none if it does not exist).
std::set<std::string> list_dir(const std::string& path, const std::string& prefix = "");

}  // namespace lola::test
