#pragma once
/// @file
/// The durable records over REST (docs/api.md, "Records"): the audit trail (JSON and CSV, with
/// the chain check), the run history with each run's events and trend (JSON and CSV), and the
/// approvals of library charts (list, approve and revoke with an electronic signature: the
/// user's password re-entered).
///
/// The routes are the second part of the route table (web/routes.h, Api::Routes()); Api's
/// dispatch hands each request of theirs to CallRecords once it knows who is asking.
/// HandleRecords is the same entry for a caller without an Api (tests). Each request runs on
/// the access control's workers (never on a server I/O thread): the reads from the store, the
/// chain check and the signatures (Argon2id, ~0.1 s each). Without the access control (only
/// when HandleRecords is called with RecordsContext::auth null) it runs on the calling thread.

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "host/host.h"
#include "store/recorder.h"
#include "store/store.h"
#include "web/api.h"
#include "web/auth.h"
#include "web/principal.h"

namespace gradeflow::web {

/// What the records routes work on. Everything is borrowed and must outlive the requests.
struct RecordsContext {
  store::Store* store{nullptr};        ///< nullptr: records are off (every records route: 404)
  store::Recorder* recorder{nullptr};  ///< audit entries are written through it when set (in
                                       ///< order with everything pushed before), else directly
  const host::Host* host{nullptr};     ///< the library whose charts are approved
  /// The access control: when set, signatures are checked by Auth::CheckSignature (its
  /// back-off after wrong passwords) and every request runs on its workers; else on the
  /// calling thread.
  Auth* auth{nullptr};
};

/// The records part of the route table (every Route has `records` set; Api::Routes() ends
/// with them).
const std::vector<Route>& RecordRoutes();

/// Answers a request matched to `route`, one of RecordRoutes(), with its path parameters:
/// 404 when records are off (no store), then the query check, the role check (a refusal is
/// audited) and the route's handler. Calls `done` exactly once, possibly later, on a worker.
void CallRecords(const Route& route, std::map<std::string, std::string> params, const HttpRequest& r,
                 const Principal& who, const RecordsContext& ctx, std::function<void(HttpResponse)> done);

/// Answers `r` when its method and path are one of RecordRoutes() (HEAD counts as GET):
/// calls `done` exactly once (moved from; possibly later, on another thread) and
/// @returns true. @returns false, leaving `done` untouched, for every other request.
bool HandleRecords(const HttpRequest& r, const Principal& who, const RecordsContext& ctx,
                   std::function<void(HttpResponse)>& done);

/// One CSV field as RFC 4180 writes it: quoted (with quotes doubled) when it holds a comma, a
/// quote, CR or LF, or begins or ends with a space; as it is otherwise.
std::string CsvField(std::string_view s);

/// Whether a CSV cell would be read as a formula by a spreadsheet: it begins with '=', '+',
/// '-', '@', a tab or CR (OWASP, "CSV Injection").
bool CsvFormulaLike(std::string_view s);

/// A text cell of an export (user, reason, message, JSON text, ...): CsvField of the text, with
/// a single quote put before it when it is CsvFormulaLike, so that a spreadsheet shows it as
/// text instead of evaluating it. Numbers are written with CsvField and are not changed.
std::string CsvText(std::string_view s);

/// Unix seconds as ISO 8601 UTC with milliseconds, e.g. "2026-12-13T05:31:02.125Z".
std::string IsoTime(double unix_seconds);

}  // namespace gradeflow::web
