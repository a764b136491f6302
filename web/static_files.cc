// Static files of the browser UI: path resolution without traversal, content types.

#include <filesystem>
#include <string>

#include "web/api.h"

namespace gradeflow::web {

bool ResolveStaticPath(const std::string& root, const std::string& path, std::string* file,
                       std::string* why) {
  namespace fs = std::filesystem;
  if (path.empty() || path[0] != '/') {
    *why = "the path must start with '/'";
    return false;
  }
  fs::path p(root);
  std::size_t i = 1;
  while (i <= path.size()) {
    std::size_t j = path.find('/', i);
    if (j == std::string::npos) j = path.size();
    const std::string seg = path.substr(i, j - i);
    if (!seg.empty()) {
      if (seg[0] == '.' || seg.find('\\') != std::string::npos || seg.find('\0') != std::string::npos ||
          seg.find(':') != std::string::npos) {
        *why = "no such file: " + path;
        return false;
      }
      p /= seg;
    }
    i = j + 1;
  }
  std::error_code ec;
  if (fs::is_directory(p, ec)) p /= "index.html";
  const fs::path base = fs::weakly_canonical(fs::path(root), ec);
  const fs::path real = fs::weakly_canonical(p, ec);
  if (ec || !fs::is_regular_file(real, ec)) {
    *why = "no such file: " + path;
    return false;
  }
  const std::string b = base.string(), r = real.string();
  if (r.size() <= b.size() || r.compare(0, b.size(), b) != 0 || r[b.size()] != '/') {
    *why = "no such file: " + path;
    return false;
  }
  *file = r;
  return true;
}

const char* ContentType(const std::string& file) {
  const auto dot = file.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : file.substr(dot + 1);
  if (ext == "html" || ext == "htm") return "text/html; charset=utf-8";
  if (ext == "js" || ext == "mjs") return "text/javascript; charset=utf-8";
  if (ext == "css") return "text/css; charset=utf-8";
  if (ext == "json" || ext == "map") return "application/json";
  if (ext == "svg") return "image/svg+xml";
  if (ext == "png") return "image/png";
  if (ext == "jpg" || ext == "jpeg") return "image/jpeg";
  if (ext == "ico") return "image/vnd.microsoft.icon";
  if (ext == "woff2") return "font/woff2";
  if (ext == "woff") return "font/woff";
  if (ext == "txt" || ext == "md") return "text/plain; charset=utf-8";
  if (ext == "xml") return "application/xml";
  if (ext == "wasm") return "application/wasm";
  return "application/octet-stream";
}

}  // namespace gradeflow::web
