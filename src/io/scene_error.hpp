// Typed input error: names the file, line, key, the value found and what is allowed.
// The command prints it as one line and exits with code 2.
#pragma once
#include <stdexcept>
#include <string>

namespace sievedem {

class SceneError : public std::runtime_error {
 public:
  SceneError(std::string file, int line, std::string key, std::string found, std::string allowed)
      : std::runtime_error(compose(file, line, key, found, allowed)),
        file_(std::move(file)), line_(line), key_(std::move(key)) {}
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& key() const { return key_; }

 private:
  static std::string compose(const std::string& file, int line, const std::string& key,
                             const std::string& found, const std::string& allowed) {
    std::string s = file;
    if (line > 0) s += ":" + std::to_string(line);
    s += ": " + key + ": " + found;
    if (!allowed.empty()) s += "; allowed: " + allowed;
    return s;
  }
  std::string file_;
  int line_;
  std::string key_;
};

}  // namespace sievedem
