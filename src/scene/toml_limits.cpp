#include "scene/toml_limits.hpp"

#include <fmt/format.h>

#include <sys/stat.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "core/errors.hpp"

namespace sievedem {

// TOML 1.0 text is UTF-8 with no control characters but tab, LF and CR. Checked before toml11 parses
// it: toml11 3.7 reads past its buffer on invalid UTF-8 in a literal string (fuzz_scene: `'\xa1'`).
void check_toml_text(const std::string& text, const std::string& file, const std::string& key) {
  int line = 1, column = 1;
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    const std::size_t n = c < 0x80 ? 1 : (c & 0xE0) == 0xC0 ? 2 : (c & 0xF0) == 0xE0 ? 3 : (c & 0xF8) == 0xF0 ? 4 : 0;
    bool ok = n > 0 && i + n <= text.size();
    uint32_t cp = n == 1 ? c : n == 2 ? c & 0x1F : n == 3 ? c & 0x0F : c & 0x07;
    for (std::size_t k = 1; ok && k < n; ++k) {
      const auto b = static_cast<unsigned char>(text[i + k]);
      ok = (b & 0xC0) == 0x80;
      cp = (cp << 6) | (b & 0x3F);
    }
    const uint32_t least[] = {0, 0, 0x80, 0x800, 0x10000};  // no overlong forms, surrogates or > U+10FFFF
    if (ok && n > 1) ok = cp >= least[n] && cp <= 0x10FFFF && !(cp >= 0xD800 && cp <= 0xDFFF);
    if (!ok)
      throw SceneError(file, line, key, fmt::format("byte 0x{:02x} at column {} is not UTF-8", c, column),
                       "UTF-8 text (TOML 1.0)");
    if ((cp < 0x20 && cp != '\t' && cp != '\n' && cp != '\r') || cp == 0x7F)
      throw SceneError(file, line, key, fmt::format("control character 0x{:02x} at column {}", cp, column),
                       "text without control characters other than tab (TOML 1.0; escape them in strings)");
    if (cp == '\n') ++line, column = 1;
    else ++column;
    i += n;
  }
}

// One pass over the text, skipping strings and comments; follows which brackets are open and whether
// it is inside a key (from a line's start, a '{' or an inline table's ',' up to '=', or a table
// header's brackets). Text that is not TOML is left to the parser to refuse.
void check_toml_limits(const std::string& text, const std::string& file, const std::string& what) {
  if (text.size() > kMaxSceneBytes)
    throw SceneError(file, 0, what, fmt::format("{} bytes", text.size()),
                     fmt::format("at most {} bytes ({} MiB)", kMaxSceneBytes, kMaxSceneBytes >> 20));
  std::vector<char> open;  // '[' arrays and '{' inline tables, innermost last
  int line = 1;
  std::size_t line_start = 0;
  bool in_key = true, header = false, key_started = false;
  int parts = 1;
  std::size_t key_length = 0;
  const std::size_t n = text.size();
  auto start_key = [&] { in_key = true, header = false, key_started = false, parts = 1, key_length = 0; };
  auto column = [&](std::size_t i) { return i - line_start + 1; };
  auto count_key = [&](std::size_t i, std::size_t chars) {
    key_length += chars;
    if (key_length > kMaxKeyLength)
      throw SceneError(file, line, what, fmt::format("a key longer than {} characters (at column {})", kMaxKeyLength, column(i)),
                       fmt::format("keys of at most {} characters", kMaxKeyLength));
  };
  for (std::size_t i = 0; i < n;) {
    const char c = text[i];
    if (c == '\n') {
      ++line, line_start = ++i;
      if (open.empty()) start_key();
      continue;
    }
    if (c == ' ' || c == '\t' || c == '\r') {
      ++i;
      continue;
    }
    if (c == '#') {
      while (i < n && text[i] != '\n') ++i;
      continue;
    }
    if (c == '"' || c == '\'') {
      const std::size_t begin = i;
      const bool multi = i + 2 < n && text[i + 1] == c && text[i + 2] == c;
      i += multi ? 3 : 1;
      for (;;) {
        if (i >= n) return;  // unterminated: the parser says so
        if (text[i] == '\\' && c == '"') {
          i += 2;
          continue;
        }
        if (text[i] == '\n') {
          if (!multi) return;
          ++line, line_start = i + 1;
        }
        if (text[i] == c && (!multi || (i + 2 < n && text[i + 1] == c && text[i + 2] == c))) break;
        ++i;
      }
      i += multi ? 3 : 1;
      for (int extra = 0; multi && extra < 2 && i < n && text[i] == c; ++extra) ++i;  // """a"""" ends in a quote
      if (in_key) key_started = true, count_key(begin, i - begin);
      continue;
    }
    if (in_key) {
      if (!key_started && !header && open.empty() && c == '[') {  // [table] or [[array of tables]]
        header = true;
        i += i + 1 < n && text[i + 1] == '[' ? 2 : 1;
        continue;
      }
      key_started = true;
      if (c == '=' && !header) {
        in_key = false;
      } else if (c == ']' && header) {
        in_key = header = false;
      } else if (c == '.') {
        if (++parts > kMaxKeyParts)
          throw SceneError(file, line, what, fmt::format("a dotted key of more than {} parts (at column {})", kMaxKeyParts, column(i)),
                           fmt::format("keys and table headers of at most {} parts", kMaxKeyParts));
      } else {
        count_key(i, 1);
      }
      ++i;
      continue;
    }
    if (c == '[' || c == '{') {
      open.push_back(c);
      if (static_cast<int>(open.size()) > kMaxNesting)
        throw SceneError(file, line, what,
                         fmt::format("arrays and inline tables nested more than {} deep (at column {})", kMaxNesting, column(i)),
                         fmt::format("at most {} levels of nesting", kMaxNesting));
      if (c == '{') start_key();
    } else if ((c == ']' || c == '}') && !open.empty()) {
      open.pop_back();
    } else if (c == ',' && !open.empty() && open.back() == '{') {
      start_key();
    }
    ++i;
  }
}

// A regular file (a FIFO would block for ever, a directory or /proc/self/mem read as empty and be
// reported as "material: missing") of at most kMaxSceneBytes, read without error.
std::string read_toml_file(const std::string& path, const std::string& allowed) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw SceneError(path, 0, "(file)", fmt::format("cannot be opened ({})", std::strerror(errno)), allowed);
  if (S_ISDIR(st.st_mode)) throw SceneError(path, 0, "(file)", "is a directory, not a regular file", allowed);
  if (!S_ISREG(st.st_mode))
    throw SceneError(path, 0, "(file)", "is not a regular file (a FIFO, socket or device)", allowed);
  const std::string too_big = fmt::format("at most {} MiB", kMaxSceneBytes >> 20);
  if (static_cast<std::uintmax_t>(st.st_size) > kMaxSceneBytes)
    throw SceneError(path, 0, "(file)", fmt::format("{} bytes", st.st_size), too_big);
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw SceneError(path, 0, "(file)", fmt::format("cannot be opened ({})", std::strerror(errno)), allowed);
  std::string text;
  char buf[65536];
  std::size_t got;
  while ((got = std::fread(buf, 1, sizeof buf, f)) > 0 && text.size() <= kMaxSceneBytes) text.append(buf, got);
  const int err = std::ferror(f) ? errno : 0;
  std::fclose(f);
  if (err != 0 || (text.empty() && st.st_size > 0))
    throw SceneError(path, 0, "(file)", fmt::format("cannot be read ({})", std::strerror(err ? err : EIO)), allowed);
  if (text.size() > kMaxSceneBytes) throw SceneError(path, 0, "(file)", "more than " + too_big, too_big);
  return text;
}

}  // namespace sievedem
