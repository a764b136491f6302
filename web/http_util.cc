#include "web/http_util.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <system_error>

#include "store/utf8.h"

namespace gradeflow::web {

std::string Decode(std::string_view s, bool* ok) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%') {
      if (i + 2 >= s.size()) {
        *ok = false;
        return out;
      }
      int v = 0;
      auto r = std::from_chars(s.data() + i + 1, s.data() + i + 3, v, 16);
      if (r.ec != std::errc() || r.ptr != s.data() + i + 3 || v == 0) {
        *ok = false;
        return out;
      }
      out += static_cast<char>(v);
      i += 2;
    } else if (s[i] == '+') {
      out += ' ';
    } else {
      out += s[i];
    }
  }
  if (!IsUtf8(out)) *ok = false;
  return out;
}

std::vector<std::string> Split(std::string_view path) {
  std::vector<std::string> seg;
  std::size_t i = 0;
  while (i < path.size()) {
    while (i < path.size() && path[i] == '/') ++i;
    std::size_t j = i;
    while (j < path.size() && path[j] != '/') ++j;
    if (j > i) seg.emplace_back(path.substr(i, j - i));
    i = j;
  }
  return seg;
}

HttpResponse JsonResponse(int status, const Json& body) {
  HttpResponse r;
  r.status = status;
  r.body = Dump(body);
  return r;
}

std::string Dump(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

std::string Echo(std::string_view input) { return ToUtf8(input, 200); }

std::size_t JsonNesting(std::string_view text) {
  std::size_t depth = 0, deepest = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

void Guard(const char* where, const std::function<void()>& body,
           const std::function<void(const std::string& what)>& fail) noexcept {
  std::string what;
  try {
    body();
    return;
  } catch (const std::exception& e) {
    what = e.what();
  } catch (...) {
    what = "unknown exception";
  }
  try {
    std::cerr << "gradeflow serve: internal error in " << where << ": " << ToUtf8(what, 500) << "\n";
    fail(what);
  } catch (...) {
    std::cerr << "gradeflow serve: internal error in " << where << ": handling it failed too\n";
  }
}

void Guarded(const char* where, const std::function<void(HttpResponse)>& answer,
             const std::function<void()>& body) noexcept {
  Guard(where, body, [&](const std::string& what) {
    answer(Api::Error(500, std::string("internal error in ") + where + ": " + what +
                               " (the server goes on; see its log)"));
  });
}

bool JsonBody::Parse(const HttpRequest& r, std::size_t limit, HttpResponse* err) {
  if (r.body.size() > limit) {
    *err = Api::Error(413, "the body has " + std::to_string(r.body.size()) + " bytes; at most " +
                               std::to_string(limit) + " are accepted");
    return false;
  }
  if (r.body.empty()) {  // no body: no fields
    j_ = Json::object();
    return true;
  }
  std::string ct = r.content_type.substr(0, r.content_type.find(';'));
  while (!ct.empty() && ct.back() == ' ') ct.pop_back();
  std::transform(ct.begin(), ct.end(), ct.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ct != "application/json") {
    *err = Api::Error(415, "the body must be JSON (Content-Type: application/json), not '" +
                               Echo(r.content_type) + "'");
    return false;
  }
  // JSON text is UTF-8 (RFC 8259); the parser's own message would quote the bad bytes.
  if (std::size_t bad = 0; !IsUtf8(r.body, &bad)) {
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02X", static_cast<unsigned char>(r.body[bad]));
    *err = Api::Error(400, "the body is not valid UTF-8: byte " + std::string(hex) + " at offset " +
                               std::to_string(bad));
    return false;
  }
  if (JsonNesting(r.body) > kMaxJsonNesting) {
    *err = Api::Error(400, "the body is nested deeper than " + std::to_string(kMaxJsonNesting) + " levels");
    return false;
  }
  try {
    j_ = Json::parse(r.body);
  } catch (const Json::exception& e) {
    *err = Api::Error(400, std::string("bad JSON: ") + e.what());
    return false;
  }
  if (!j_.is_object()) {
    *err = Api::Error(400, "the body must be a JSON object");
    return false;
  }
  return true;
}

bool JsonBody::Only(std::initializer_list<const char*> allowed, HttpResponse* err) const {
  for (const auto& [k, v] : j_.items()) {
    bool ok = false;
    for (const char* a : allowed) ok = ok || k == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      *err = Api::Error(400, "unknown field '" + Echo(k) + "' (accepted: " + list + ")", k);
      return false;
    }
  }
  return true;
}

bool JsonBody::String(const char* k, std::string* out, HttpResponse* err) const {
  if (!j_.contains(k)) return true;
  if (!j_[k].is_string()) return Wrong(k, "a string", err);
  *out = j_[k].get<std::string>();
  if (out->size() > 1000) {
    *err = Api::Error(400, std::string("field '") + k + "': longer than 1000 characters", k);
    return false;
  }
  return true;
}

bool JsonBody::String(const char* k, bool required, std::string* out, HttpResponse* err) const {
  if (required && (!j_.contains(k) || (j_[k].is_string() && j_[k].get<std::string>().empty()))) {
    *err = Api::Error(400, std::string("field '") + k + "' is required", k);
    return false;
  }
  return String(k, out, err);
}

bool JsonBody::Number(const char* k, double* out, HttpResponse* err) const {
  if (!j_.contains(k)) return true;
  if (!j_[k].is_number()) return Wrong(k, "a number", err);
  *out = j_[k].get<double>();
  if (!std::isfinite(*out)) return Wrong(k, "a finite number", err);
  return true;
}

bool JsonBody::Bool(const char* k, bool* out, HttpResponse* err) const {
  if (!j_.contains(k)) return true;
  if (!j_[k].is_boolean()) return Wrong(k, "true or false", err);
  *out = j_[k].get<bool>();
  return true;
}

bool JsonBody::Wrong(const char* k, const char* what, HttpResponse* err) const {
  *err = Api::Error(400, std::string("field '") + k + "': expected " + what + ", got " +
                             j_[k].type_name() + " " + Echo(Dump(j_[k])),
                    k);
  return false;
}

}  // namespace gradeflow::web
