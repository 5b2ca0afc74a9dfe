// The bounds on a TOML text (scene, --set value or sweep) checked before the TOML parser sees it,
// and the reading of a TOML file.
#pragma once
#include <cstddef>
#include <string>

namespace sievedem {

// Limits on a scene's text, checked (with the strings and comments skipped) before the TOML parser
// sees it, so that no input can exhaust the parser's stack or time: a scene file (or a --set value)
// of at most kMaxSceneBytes, arrays and inline tables nested at most kMaxNesting deep, a key (or
// table header) of at most kMaxKeyParts dotted parts and kMaxKeyLength characters.
inline constexpr std::size_t kMaxSceneBytes = std::size_t(16) << 20;  // 16 MiB: ~200 000 [[particle]] tables
inline constexpr int kMaxNesting = 32;
inline constexpr int kMaxKeyParts = 32;
inline constexpr std::size_t kMaxKeyLength = 256;

// Refuses (SceneError naming `file`, the line and the limit) a text beyond the limits above.
void check_toml_limits(const std::string& text, const std::string& file, const std::string& key);
// Refuses (SceneError naming `file`, the line and the column) text that is not UTF-8 or holds control
// characters other than tab, LF and CR (TOML 1.0; toml11 3.7 reads past its buffer on invalid UTF-8).
void check_toml_text(const std::string& text, const std::string& file, const std::string& key);

// The text of a TOML file (scene or sweep): refused (SceneError naming path, `allowed` saying what
// is expected) unless a regular file of at most kMaxSceneBytes read without error; never opens a FIFO.
std::string read_toml_file(const std::string& path, const std::string& allowed);

}  // namespace sievedem
