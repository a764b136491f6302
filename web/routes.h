#pragma once
/// @file
/// The one route table of the REST API (docs/api.md). Each route is written once, as a Route:
/// its method and path pattern, the role-matrix action it needs (web/auth.h Permissions(): the
/// least role, whether a reason or an electronic signature is needed), the query parameters
/// it accepts, its request body and answers, and its handler. From the table are derived:
///  - dispatch (Api, web/api.h): the match of method and path, 404 and 405 with `Allow`;
///  - the refusal of unknown query parameters and of bad encodings;
///  - the role checks (before the handler, or by the handler at its point, see Access);
///  - which routes answer without credentials (logging in, the OpenAPI document);
///  - the API's index (GET /api/v1) and the OpenAPI document (web/openapi.cc).
///
/// The table is Api::Routes(): the live plant's routes (web/api_routes.cc) followed by the
/// durable records' (web/records_api.cc, RecordRoutes()).

#include <cstdint>
#include <functional>
#include <initializer_list>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "store/store.h"
#include "web/auth.h"
#include "web/message.h"
#include "web/principal.h"

namespace gradeflow::web {

class Api;
struct RecordsContext;
struct Route;

/// Who decides whether a principal may call a route.
enum class Access {
  kRole,      ///< the dispatcher checks Route::permission before the handler runs
  kHandler,   ///< the handler checks it, at its point (a signature's body is read first; a
              ///< command's action is the command's own, "command.<kind>")
  kAnyone,    ///< no credentials needed (logging in, the OpenAPI document)
};

/// A query parameter a route accepts, with its OpenAPI schema ({"type": "integer"}, ...).
struct QueryParam {
  std::string name;
  Json schema;
};

/// The query string of one request, checked against the parameters its route accepts. Every
/// check answers false with the refusal (400 naming the parameter) in *err; a parameter that
/// is absent leaves *out as it was.
class Query {
 public:
  /// @returns false with *err for bad percent-encoding or a parameter the route does not accept.
  bool Parse(const std::string& target, const std::vector<QueryParam>& accepted, HttpResponse* err);
  bool Has(const std::string& name) const { return values_.count(name) != 0; }
  /// The value as it is ("" when absent).
  std::string String(const std::string& name) const;
  /// A non-negative integer.
  bool Unsigned(const std::string& name, std::uint64_t* out, HttpResponse* err) const;
  /// An integer of at least `min`.
  bool Integer(const std::string& name, std::int64_t min, std::int64_t* out, HttpResponse* err) const;
  /// A finite number.
  bool Number(const std::string& name, double* out, HttpResponse* err) const;
  bool Number(const std::string& name, std::optional<double>* out, HttpResponse* err) const;
  /// `limit`: 1 or more (default `def`), capped at `cap`.
  bool Limit(std::size_t def, std::size_t cap, std::size_t* out, HttpResponse* err) const;
  /// One of `allowed`.
  bool OneOf(const std::string& name, std::initializer_list<const char*> allowed, std::string* out,
             HttpResponse* err) const;

 private:
  std::map<std::string, std::string> values_;
};

/// What the dispatcher's audit trail keeps of a state-changing request (the handler fills in
/// its target, values and reason); `record` false: nothing is written.
struct RouteAudit {
  bool record{false};
  store::AuditEntry entry;
};

/// One call of a route's handler: the route, the request and who sent it, the path
/// parameters, the checked query, and the answer. The handler calls `done` exactly once (on
/// this thread or later on another).
struct RouteCall {
  const Route& route;
  const HttpRequest& request;
  const AuthResult& auth;
  std::map<std::string, std::string> params;  ///< {name} of the pattern → decoded segment
  Query query;
  std::function<void(HttpResponse)> done;
  Api* api{nullptr};                        ///< the live plant's routes
  const RecordsContext* records{nullptr};   ///< the records routes
  std::shared_ptr<RouteAudit> audit{};      ///< the live plant's routes: their audit entry

  const Principal& principal() const { return auth.principal; }
  const std::string& param(const std::string& name) { return params[name]; }
  /// Answers with `Cache-Control: no-store` (no API answer is cached).
  void Answer(HttpResponse r);
};

using RouteHandler = void (*)(RouteCall& call);

struct Route {
  std::string method{};             ///< GET, PUT, POST, DELETE (HEAD is answered as GET)
  std::string pattern{};            ///< e.g. /api/v1/runs/{id}/events; {name} is one segment
  std::string summary{};            ///< one line, for the index and the OpenAPI document
  std::string permission{"read"};   ///< the role-matrix action (web/auth.h PermissionFor)
  Access access{Access::kRole};
  std::vector<QueryParam> query{};  ///< accepted query parameters (any other is refused)
  Json body = nullptr;              ///< the request body's schema; null: no body is read
  bool body_required{true};         ///< whether the OpenAPI document says the body is required
  /// Answers beyond the common ones (401, 403, 429; with a body 400, 413, 415, 503), each
  /// status with its OpenAPI response object.
  std::vector<std::pair<int, Json>> responses{};
  RouteHandler handler{nullptr};
  bool records{false};              ///< a records route (web/records_api.h): audits itself
};

/// The route of `method` and `path` (path segments already split and decoded) in `routes`:
/// of those whose pattern matches and whose method is `method` (HEAD matches GET), the one
/// with the fewest parameters (a literal segment beats {name}; then the first), with its path
/// parameters in *params. nullptr when none; *allowed then holds the methods of the
/// patterns that match (empty: no such resource).
const Route* MatchRoute(const std::vector<Route>& routes, const std::string& method,
                        const std::vector<std::string>& segments,
                        std::map<std::string, std::string>* params, std::vector<std::string>* allowed);

/// Whether `who` may call `route` by its permission; *err gets the 403 naming the role needed
/// when not.
bool RouteAllowed(const Route& route, const Principal& who, HttpResponse* err);

/// OpenAPI helpers for the route table's body and answer schemas.
namespace schema {
Json Ref(const std::string& name);                      ///< #/components/schemas/<name>
Json T(const char* type);                               ///< {"type": type}
Json Nullable(const char* type);
Json Enum(std::vector<std::string> values);
Json Array(const Json& items);
/// An object with these properties; `closed`: no other properties.
Json Obj(std::initializer_list<std::pair<const char*, Json>> props, std::vector<std::string> required = {},
         bool closed = true);
/// A response: its description and, when given, its JSON (or `type`) content.
Json Resp(const std::string& description, const Json& body = nullptr, const char* type = "application/json");
}  // namespace schema

}  // namespace gradeflow::web
