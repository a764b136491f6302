#pragma once
/// @file
/// One HTTP request and its answer, as the REST API sees them (without any networking: the
/// Beast server, web/server.h, turns the wire form into these and back; tests build them).

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace gradeflow::web {

using Json = nlohmann::ordered_json;

struct HttpRequest {
  std::string method;        ///< GET, PUT, POST, ...
  std::string target;        ///< path and query, e.g. /api/v1/runs/r1/events?since=3
  std::string content_type;  ///< the Content-Type header ("" when absent)
  std::string body;
  std::string client;        ///< the client's address (rate limits, audit)
  std::string cookie;        ///< the Cookie header ("" when absent)
  std::string authorization; ///< the Authorization header ("" when absent)
  std::string csrf;          ///< the X-CSRF-Token header ("" when absent)
  bool secure{false};        ///< the request came over TLS (the session cookie is Secure)
};

struct HttpResponse {
  int status{200};
  std::string content_type{"application/json"};
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
};

}  // namespace gradeflow::web
