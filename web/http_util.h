#pragma once
/// @file
/// Small request helpers shared by the REST routes (web/api.cc, web/records_api.cc).

#include <cstddef>
#include <functional>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include "web/api.h"

namespace gradeflow::web {

/// Percent-decodes a query or path part ('+' is a space). Sets *ok to false for a bad
/// escape, NUL or a result that is not valid UTF-8, and leaves it alone otherwise, so one flag
/// can collect several calls.
std::string Decode(std::string_view s, bool* ok);
/// Splits a path into its non-empty segments.
std::vector<std::string> Split(std::string_view path);
/// A JSON response with a status. Never throws on strings that are not valid UTF-8: they are
/// serialized with U+FFFD for the bad bytes (the checks before should have refused them).
HttpResponse JsonResponse(int status, const Json& body);
/// Compact JSON text that never throws (invalid UTF-8 in strings becomes U+FFFD).
std::string Dump(const Json& j);
/// Input quoted in a message: valid UTF-8 (U+FFFD for bad bytes), at most 200 bytes ("…" when
/// cut).
std::string Echo(std::string_view input);

/// The deepest nesting of arrays and objects in JSON text (brackets inside strings do not
/// count); bodies nested deeper than kMaxJsonNesting are refused before they are parsed.
std::size_t JsonNesting(std::string_view text);
constexpr std::size_t kMaxJsonNesting = 64;

/// Runs `body` as one step of answering a request, on whatever thread it runs: an exception
/// escaping it is written to stderr ("gradeflow serve: internal error in WHERE: ...") and
/// answered 500 through `answer`, which must accept being called again when the body had
/// answered already (Api::Handle's answer does). Never throws.
void Guarded(const char* where, const std::function<void(HttpResponse)>& answer,
             const std::function<void()>& body) noexcept;
/// The same last resort for handlers that do not answer with an HttpResponse (the server's
/// session handlers): an exception escaping `body` is written to stderr and its message handed
/// to `fail` (which answers or closes the connection). Never throws.
void Guard(const char* where, const std::function<void()>& body,
           const std::function<void(const std::string& what)>& fail) noexcept;

/// A JSON request body, checked field by field. Every check answers false with the refusal
/// in *err (a 4xx naming the field); a field that is absent is left as it was.
class JsonBody {
 public:
  /// At most `limit` bytes (413), Content-Type application/json (415), valid UTF-8 (400,
  /// naming the offset of the first bad byte), nested at most kMaxJsonNesting deep (400), a
  /// JSON object (400); an empty body is an object without fields.
  bool Parse(const HttpRequest& r, std::size_t limit, HttpResponse* err);
  /// Refuses fields that are not in `allowed`.
  bool Only(std::initializer_list<const char*> allowed, HttpResponse* err) const;
  bool Has(const char* k) const { return j_.contains(k); }
  /// A string of at most 1000 characters.
  bool String(const char* k, std::string* out, HttpResponse* err) const;
  /// The same; `required` also refuses it absent or empty.
  bool String(const char* k, bool required, std::string* out, HttpResponse* err) const;
  /// A finite number.
  bool Number(const char* k, double* out, HttpResponse* err) const;
  bool Bool(const char* k, bool* out, HttpResponse* err) const;
  const Json& json() const { return j_; }

 private:
  bool Wrong(const char* k, const char* what, HttpResponse* err) const;
  Json j_;
};

}  // namespace gradeflow::web
