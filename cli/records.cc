#include "cli/records.h"

#include <pwd.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "base/text.h"
#include "base/file.h"
#include "charts/xml.h"
#include "store/store.h"

namespace gradeflow::cli {
namespace {

namespace fs = std::filesystem;
using store::Json;
using store::Role;

constexpr int kOk = 0, kRefused = 1, kUsage = 2, kStoreError = 3;

/// The local account running the command: who the audit trail names for administration done
/// with file access to the database.
std::string OsUser() {
  if (const passwd* pw = getpwuid(geteuid()); pw && pw->pw_name) return pw->pw_name;
  return "uid " + std::to_string(geteuid());
}

std::string IsoTime(double t) {
  const auto secs = static_cast<std::time_t>(std::floor(t));
  const int ms = std::min(999, static_cast<int>(std::lround((t - std::floor(t)) * 1000)));
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[72];
  std::snprintf(out, sizeof out, "%s.%03dZ", buf, ms);
  return out;
}

/// "2026-12-13", "2026-12-13T05:00", "2026-12-13T05:00:00Z" (UTC) or Unix seconds.
bool ParseTime(const std::string& s, double* t) {
  if (s.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end && *end == '\0' && std::isfinite(v) && s.find('-', 1) == std::string::npos) {
    *t = v;
    return true;
  }
  std::tm tm{};
  int n = 0;
  int y = 0, mo = 0, d = 0, h = 0, mi = 0;
  double sec = 0;
  const int got = std::sscanf(s.c_str(), "%4d-%2d-%2d%n", &y, &mo, &d, &n);
  if (got != 3) return false;
  std::string rest = s.substr(static_cast<std::size_t>(n));
  if (!rest.empty() && (rest[0] == 'T' || rest[0] == ' ')) {
    int m = 0;
    if (std::sscanf(rest.c_str() + 1, "%2d:%2d%n", &h, &mi, &m) != 2) return false;
    rest = rest.substr(1 + static_cast<std::size_t>(m));
    if (!rest.empty() && rest[0] == ':') {
      int k = 0;
      if (std::sscanf(rest.c_str() + 1, "%lf%n", &sec, &k) != 1) return false;
      rest = rest.substr(1 + static_cast<std::size_t>(k));
    }
  }
  if (!(rest.empty() || rest == "Z")) return false;
  if (mo < 1 || mo > 12 || d < 1 || d > 31 || h > 23 || mi > 59 || sec < 0 || sec >= 61)
    return false;
  tm.tm_year = y - 1900;
  tm.tm_mon = mo - 1;
  tm.tm_mday = d;
  tm.tm_hour = h;
  tm.tm_min = mi;
  *t = static_cast<double>(timegm(&tm)) + sec;
  return true;
}

/// Reads a password: the first line of `file`, or from the terminal without echo (twice when
/// `confirm`). @returns false with *error.
bool ReadPassword(const std::string& file, const std::string& prompt, bool confirm,
                  std::string* password, std::string* error) {
  if (!file.empty()) {
    // Like the audit key file: a password file others can read is refused (a pipe, such as
    // <(...), is not a file others can read later).
    if (struct stat sb {}; ::stat(file.c_str(), &sb) == 0 && S_ISREG(sb.st_mode) && (sb.st_mode & 077)) {
      char mode[8];
      std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(sb.st_mode & 07777));
      *error = "password file " + file + " is accessible by group or others (mode " + mode +
               "); refusing to use it: chmod 600 " + file;
      return false;
    }
    std::string text, why;
    if (!ReadTextFile(file, &text, &why)) {
      *error = "cannot read password file " + file + ": " + why;
      return false;
    }
    *password = text.substr(0, text.find('\n'));
    if (!password->empty() && password->back() == '\r') password->pop_back();
    return true;
  }
  if (!isatty(STDIN_FILENO)) {
    *error = "no password: give --password-file FILE (first line), or run on a terminal "
             "(passwords are never taken from the command line)";
    return false;
  }
  auto ask = [&](const std::string& p, std::string* out) {
    termios old{};
    tcgetattr(STDIN_FILENO, &old);
    termios quiet = old;
    quiet.c_lflag &= ~static_cast<tcflag_t>(ECHO);
    quiet.c_lflag |= ECHONL;
    std::cerr << p << std::flush;
    tcsetattr(STDIN_FILENO, TCSAFLUSH, &quiet);
    const bool ok = static_cast<bool>(std::getline(std::cin, *out));
    tcsetattr(STDIN_FILENO, TCSAFLUSH, &old);
    return ok;
  };
  if (!ask(prompt + ": ", password)) {
    *error = "no password entered";
    return false;
  }
  if (confirm) {
    std::string again;
    if (!ask("Again: ", &again) || again != *password) {
      *error = "the two passwords differ";
      return false;
    }
  }
  return true;
}

std::unique_ptr<store::Store> OpenStore(const RecordsArgs& a, bool must_exist,
                                        std::ostream& err, const char* cmd, bool inspect = false) {
  if (a.store.empty()) {
    err << "gradeflow " << cmd << ": --store DB is required\n";
    return nullptr;
  }
  const bool existed = fs::exists(a.store);
  if (must_exist && !existed) {
    err << "gradeflow " << cmd << ": no database " << a.store << "\n";
    return nullptr;
  }
  store::StoreOptions o;
  o.path = a.store;
  o.key_file = a.key;
  o.init = a.init;
  o.inspect = inspect;
  std::string error;
  auto s = store::Store::Open(o, &error);
  if (!s) {
    err << "gradeflow " << cmd << ": " << error << "\n";
    return nullptr;
  }
  if (!existed)
    err << "gradeflow " << cmd << ": created database " << a.store << " and its audit key "
        << s->options().key_file << " (keep the key outside the database's backups)\n";
  return s;
}

/// Appends one audit entry done from the command line. @returns false (with a message).
bool Audit(store::Store* s, std::ostream& err, const std::string& user, const std::string& role,
           const std::string& action, const std::string& target, Json what, Json old_value,
           Json new_value, bool accepted, int status, const std::string& message,
           const std::string& reason = "") {
  store::AuditEntry e;
  e.user = user;
  e.role = role;
  e.client = "cli";
  e.action = action;
  e.target = target;
  e.what = std::move(what);
  e.old_value = std::move(old_value);
  e.new_value = std::move(new_value);
  e.reason = reason;
  e.result = accepted ? "accepted" : "refused";
  e.status = status;
  e.message = message;
  std::string error;
  if (!s->Append(&e, &error)) {
    err << "gradeflow: cannot write the audit entry: " << error << "\n";
    return false;
  }
  return true;
}

std::optional<Role> RoleOption(const std::string& r, std::ostream& err, const char* cmd) {
  auto role = store::ParseRole(r);
  if (!role)
    err << "gradeflow " << cmd << ": unknown role '" << r
        << "' (viewer, operator, engineer or admin)\n";
  return role;
}

// ------------------------------------------------------------------------------------------
// users

int UsersCommand(const RecordsArgs& a, std::ostream& out, std::ostream& err) {
  const std::string me = OsUser();
  if (*a.users_add) {
    auto role = RoleOption(a.role, err, "users add");
    if (!role) return kUsage;
    std::string password, error;
    if (!ReadPassword(a.password_file, "Password for " + a.name, true, &password, &error)) {
      err << "gradeflow users add: " << error << "\n";
      return kUsage;
    }
    auto s = OpenStore(a, false, err, "users add");
    if (!s) return kStoreError;
    if (!s->AddUser(a.name, *role, password, &error)) {
      err << "gradeflow users add: " << error << "\n";
      Audit(s.get(), err, me, "", "user.add", a.name, Json{{"name", a.name}, {"role", a.role}},
            nullptr, nullptr, false, 400, error);
      return kRefused;
    }
    if (!Audit(s.get(), err, me, "", "user.add", a.name, Json{{"name", a.name}, {"role", a.role}},
               nullptr, Json{{"role", a.role}}, true, 200, "user added"))
      return kStoreError;
    out << "added user " << a.name << " (" << a.role << ")\n";
    return kOk;
  }
  if (*a.users_list) {
    auto s = OpenStore(a, true, err, "users list");
    if (!s) return kStoreError;
    std::string error;
    const auto users = s->Users(&error);
    if (!error.empty()) {
      err << "gradeflow users list: " << error << "\n";
      return kStoreError;
    }
    if (a.json) {
      Json j = Json::array();
      for (const auto& u : users)
        j.push_back({{"name", u.name}, {"role", store::RoleName(u.role)},
                     {"created", IsoTime(u.created)}, {"disabled", u.disabled}});
      out << j.dump(2) << "\n";
      return kOk;
    }
    out << "name                 role      created                   state\n";
    for (const auto& u : users) {
      char line[256];
      std::snprintf(line, sizeof line, "%-20s %-9s %-25s %s\n", u.name.c_str(),
                    store::RoleName(u.role), IsoTime(u.created).c_str(),
                    u.disabled ? "disabled" : "enabled");
      out << line;
    }
    return kOk;
  }
  if (*a.users_passwd) {
    auto s = OpenStore(a, true, err, "users passwd");
    if (!s) return kStoreError;
    std::string password, error;
    if (!s->FindUser(a.name, &error)) {
      err << "gradeflow users passwd: " << error << "\n";
      return kRefused;
    }
    if (!ReadPassword(a.password_file, "New password for " + a.name, true, &password, &error)) {
      err << "gradeflow users passwd: " << error << "\n";
      return kUsage;
    }
    const bool ok = s->SetPassword(a.name, password, &error);
    Audit(s.get(), err, me, "", "user.passwd", a.name, Json{{"name", a.name}}, nullptr, nullptr,
          ok, ok ? 200 : 400, ok ? "password changed" : error);
    if (!ok) {
      err << "gradeflow users passwd: " << error << "\n";
      return kRefused;
    }
    out << "changed the password of " << a.name << "\n";
    return kOk;
  }
  if (*a.users_role) {
    auto role = RoleOption(a.role, err, "users role");
    if (!role) return kUsage;
    auto s = OpenStore(a, true, err, "users role");
    if (!s) return kStoreError;
    std::string error;
    auto u = s->FindUser(a.name, &error);
    if (!u) {
      err << "gradeflow users role: " << error << "\n";
      return kRefused;
    }
    const bool ok = s->SetRole(a.name, *role, &error);
    Audit(s.get(), err, me, "", "user.role", a.name, Json{{"name", a.name}, {"role", a.role}},
          store::RoleName(u->role), a.role, ok, ok ? 200 : 400, ok ? "role changed" : error);
    if (!ok) {
      err << "gradeflow users role: " << error << "\n";
      return kRefused;
    }
    out << a.name << ": " << store::RoleName(u->role) << " -> " << a.role << "\n";
    return kOk;
  }
  if (*a.users_disable || *a.users_enable) {
    const bool disable = a.users_disable->parsed();
    const char* cmd = disable ? "users disable" : "users enable";
    auto s = OpenStore(a, true, err, cmd);
    if (!s) return kStoreError;
    std::string error;
    const bool ok = s->SetDisabled(a.name, disable, &error);
    Audit(s.get(), err, me, "", disable ? "user.disable" : "user.enable", a.name,
          Json{{"name", a.name}}, nullptr, nullptr, ok, ok ? 200 : 400,
          ok ? (disable ? "user disabled" : "user enabled") : error);
    if (!ok) {
      err << "gradeflow " << cmd << ": " << error << "\n";
      return kRefused;
    }
    out << (disable ? "disabled " : "enabled ") << a.name << "\n";
    return kOk;
  }
  if (*a.key_add) {
    auto role = RoleOption(a.role, err, "users key add");
    if (!role) return kUsage;
    auto s = OpenStore(a, false, err, "users key add");
    if (!s) return kStoreError;
    std::string secret, error;
    auto k = s->CreateApiKey(a.key_name, *role, &secret, &error);
    if (!k) {
      err << "gradeflow users key add: " << error << "\n";
      return kRefused;
    }
    if (!Audit(s.get(), err, me, "", "key.add", k->id, Json{{"name", a.key_name}, {"role", a.role}},
               nullptr, Json{{"id", k->id}, {"role", a.role}}, true, 200, "API key created")) {
      s->RevokeApiKey(k->id, nullptr);  // an unaudited key must not stay valid
      return kStoreError;
    }
    out << secret << "\n";  // the only time the secret is shown; nothing else on stdout
    err << "created API key " << k->id << " for " << a.key_name << " (" << a.role
        << "); the key is printed once and cannot be shown again\n";
    return kOk;
  }
  if (*a.key_list) {
    auto s = OpenStore(a, true, err, "users key list");
    if (!s) return kStoreError;
    std::string error;
    const auto keys = s->ApiKeys(&error);
    if (a.json) {
      Json j = Json::array();
      for (const auto& k : keys)
        j.push_back({{"id", k.id}, {"name", k.name}, {"role", store::RoleName(k.role)},
                     {"created", IsoTime(k.created)}, {"revoked", k.revoked}});
      out << j.dump(2) << "\n";
      return kOk;
    }
    out << "id                   name                 role      created                   state\n";
    for (const auto& k : keys) {
      char line[512];
      std::snprintf(line, sizeof line, "%-20s %-20s %-9s %-25s %s\n", k.id.c_str(),
                    k.name.c_str(), store::RoleName(k.role), IsoTime(k.created).c_str(),
                    k.revoked ? "revoked" : "valid");
      out << line;
    }
    return kOk;
  }
  if (*a.key_revoke) {
    auto s = OpenStore(a, true, err, "users key revoke");
    if (!s) return kStoreError;
    std::string error;
    const bool ok = s->RevokeApiKey(a.key_id, &error);
    Audit(s.get(), err, me, "", "key.revoke", a.key_id, Json{{"id", a.key_id}}, nullptr, nullptr,
          ok, ok ? 200 : 404, ok ? "API key revoked" : error);
    if (!ok) {
      err << "gradeflow users key revoke: " << error << "\n";
      return kRefused;
    }
    out << "revoked API key " << a.key_id << "\n";
    return kOk;
  }
  err << "gradeflow users: give a subcommand (add, list, passwd, role, disable, enable, key)\n";
  return kUsage;
}

// ------------------------------------------------------------------------------------------
// audit

/// RFC 4180 field: quoted when it holds a comma, a quote, CR or LF; quotes doubled.
std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + '"';
}

std::string JsonText(const Json& j) {
  return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

/// A text cell (OWASP, "CSV Injection"): a single quote before a cell beginning with '=', '+',
/// '-', '@', a tab or CR, so that a spreadsheet shows it as text instead of evaluating it.
std::string CsvText(const std::string& s) {
  const bool formula = !s.empty() && (s[0] == '=' || s[0] == '+' || s[0] == '-' || s[0] == '@' ||
                                      s[0] == '\t' || s[0] == '\r');
  return CsvField(formula ? "'" + s : s);
}

/// A JSON value's cell: its JSON text, as a text cell unless it is a number.
std::string CsvJsonText(const Json& j) {
  return j.is_number() ? CsvField(JsonText(j)) : CsvText(JsonText(j));
}

int AuditCommand(const RecordsArgs& a, std::ostream& out, std::ostream& err) {
  if (*a.audit_verify) {
    auto s = OpenStore(a, true, err, "audit verify", true);
    if (!s) return kStoreError;
    const store::VerifyReport r = s->Verify();
    (r.ok ? out : err) << a.store << ": " << r.message << "\n";
    return r.ok ? kOk : kRefused;
  }
  if (*a.audit_export) {
    store::AuditQuery q;
    double t = 0;
    if (!a.since.empty()) {
      if (!ParseTime(a.since, &t)) {
        err << "gradeflow audit export: --since " << a.since
            << ": not a time (2026-12-13T05:00:00Z, 2026-12-13 or Unix seconds)\n";
        return kUsage;
      }
      q.since = t;
    }
    if (!a.until.empty()) {
      if (!ParseTime(a.until, &t)) {
        err << "gradeflow audit export: --until " << a.until
            << ": not a time (2026-12-13T05:00:00Z, 2026-12-13 or Unix seconds)\n";
        return kUsage;
      }
      q.until = t;
    }
    auto s = OpenStore(a, true, err, "audit export", true);
    if (!s) return kStoreError;
    std::ofstream file;
    std::ostream* o = &out;
    if (!a.output.empty() && a.output != "-") {
      file.open(a.output, std::ios::binary | std::ios::trunc);
      if (!file) {
        err << "gradeflow audit export: cannot write " << a.output << "\n";
        return kRefused;
      }
      o = &file;
    }
    const bool csv = a.format == "csv";
    if (csv)
      *o << "seq,time,unix_time,user,role,client,action,target,what,old_value,new_value,reason,"
            "result,status,message,mac\r\n";
    else
      *o << "[";
    q.limit = 1000;
    std::int64_t n = 0;
    for (;;) {
      std::string error;
      const auto page = s->Audit(q, &error);
      if (!error.empty()) {
        err << "gradeflow audit export: " << error << "\n";
        return kStoreError;
      }
      for (const auto& e : page) {
        char unix_time[40];
        std::snprintf(unix_time, sizeof unix_time, "%.6f", e.time);
        if (csv) {
          *o << e.seq << ',' << IsoTime(e.time) << ',' << unix_time << ',' << CsvText(e.user)
             << ',' << CsvText(e.role) << ',' << CsvText(e.client) << ','
             << CsvText(e.action) << ',' << CsvText(e.target) << ','
             << CsvJsonText(e.what) << ',' << CsvJsonText(e.old_value) << ','
             << CsvJsonText(e.new_value) << ',' << CsvText(e.reason) << ','
             << CsvText(e.result) << ',' << e.status << ',' << CsvText(e.message) << ','
             << e.mac << "\r\n";
        } else {
          Json j = {{"seq", e.seq}, {"time", IsoTime(e.time)}, {"unix_time", e.time},
                    {"user", e.user}, {"role", e.role}, {"client", e.client},
                    {"action", e.action}, {"target", e.target}, {"what", e.what},
                    {"old_value", e.old_value}, {"new_value", e.new_value},
                    {"reason", e.reason}, {"result", e.result}, {"status", e.status},
                    {"message", e.message}, {"mac", e.mac}};
          *o << (n ? ",\n" : "\n") << JsonText(j);
        }
        ++n;
      }
      if (page.size() < q.limit) break;
      q.after_seq = page.back().seq;
    }
    if (!csv) *o << (n ? "\n]\n" : "]\n");
    o->flush();
    if (!*o) {
      err << "gradeflow audit export: write error on " << (a.output.empty() ? "stdout" : a.output)
          << "\n";
      return kRefused;
    }
    if (!a.output.empty() && a.output != "-")
      err << "exported " << n << " audit entries to " << a.output << "\n";
    return kOk;
  }
  err << "gradeflow audit: give a subcommand (verify, export)\n";
  return kUsage;
}

// ------------------------------------------------------------------------------------------
// approve

struct ChartFile {
  std::string path, id, hash;
};

int ApproveCommand(const RecordsArgs& a, std::ostream& out, std::ostream& err) {
  if (a.list) {
    auto s = OpenStore(a, true, err, "approve --list");
    if (!s) return kStoreError;
    std::string error;
    const auto list = s->Approvals(&error);
    if (a.json) {
      Json j = Json::array();
      for (const auto& ap : list)
        j.push_back({{"chart", ap.chart_id}, {"hash", ap.chart_hash}, {"user", ap.user},
                     {"time", IsoTime(ap.time)}, {"meaning", ap.meaning},
                     {"revoked", ap.revoked}});
      out << j.dump(2) << "\n";
      return kOk;
    }
    for (const auto& ap : list)
      out << ap.chart_id << "  " << ap.chart_hash << "  " << ap.user << "  " << IsoTime(ap.time)
          << "  " << (ap.revoked ? "revoked" : "in force") << "  " << ap.meaning << "\n";
    return kOk;
  }
  if (a.user.empty()) {
    err << "gradeflow approve: --user U is required (the engineer who signs)\n";
    return kUsage;
  }
  // The charts: files given, or every *.xml of a library folder.
  std::vector<std::string> paths = a.charts;
  if (!a.library.empty()) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(a.library, ec))
      if (entry.is_regular_file() && entry.path().extension() == ".xml")
        paths.push_back(entry.path().string());
    if (ec) {
      err << "gradeflow approve: --library " << a.library << ": " << ec.message() << "\n";
      return kRefused;
    }
    std::sort(paths.begin(), paths.end());
    if (paths.empty()) {
      err << "gradeflow approve: --library " << a.library << " holds no chart (*.xml)\n";
      return kRefused;
    }
  }
  if (paths.empty() && !(a.revoke && !a.hashes.empty())) {
    err << "gradeflow approve: give chart files, --library DIR"
        << (a.revoke ? " or --hash HASH" : "") << "\n";
    return kUsage;
  }
  // Read and check every chart before anything is recorded: all or nothing.
  std::vector<ChartFile> charts;
  for (const auto& p : paths) {
    std::string text, why;
    if (!ReadTextFile(p, &text, &why)) {
      err << "gradeflow approve: cannot read chart " << p << ": " << why << "\n";
      return kRefused;
    }
    if (!a.revoke) {
      std::vector<charts::Problem> problems;
      if (!charts::LoadChartXml(text, {}, &problems)) {
        for (const auto& pr : problems)
          if (pr.severity == charts::Problem::Severity::kError)
            err << p << ": " << pr.ToString() << "\n";
        err << "gradeflow approve: " << p << " is not a valid chart; nothing approved\n";
        return kRefused;
      }
    }
    charts.push_back({p, fs::path(p).stem().string(), store::ContentHash(text)});
  }
  for (const auto& h : a.hashes) charts.push_back({"", "", h});

  const std::string action = a.revoke ? "approve.revoke" : "approve";
  Json what = {{"meaning", a.meaning}, {"charts", Json::array()}};
  for (const auto& c : charts) what["charts"].push_back({{"chart", c.id}, {"hash", c.hash}});
  const std::string target = charts.size() == 1 ? charts[0].id : "";

  std::string password, error;
  if (!ReadPassword(a.password_file, "Password of " + a.user + " (signature: " +
                                         (a.revoke ? std::string("revoke approval") : a.meaning) +
                                         ")",
                    false, &password, &error)) {
    err << "gradeflow approve: " << error << "\n";
    return kUsage;
  }
  auto s = OpenStore(a, true, err, "approve");
  if (!s) return kStoreError;
  auto user = s->CheckPassword(a.user, password, &error);
  if (!user) {
    Audit(s.get(), err, a.user, "", action, target, what, nullptr, nullptr, false, 401,
          "signature refused: " + error, a.reason);
    err << "gradeflow approve: signature refused for " << a.user << ": " << error << "\n";
    return kRefused;
  }
  const std::string role = store::RoleName(user->role);
  if (user->role < Role::kEngineer) {
    const std::string m = a.user + " is " + role + "; approving charts needs engineer or admin";
    Audit(s.get(), err, a.user, role, action, target, what, nullptr, nullptr, false, 403, m,
          a.reason);
    err << "gradeflow approve: refused: " << m << "\n";
    return kRefused;
  }
  int failures = 0;
  for (const auto& c : charts) {
    Json one = {{"chart", c.id}, {"hash", c.hash}, {"meaning", a.meaning}};
    if (!c.path.empty()) one["file"] = c.path;
    bool ok;
    if (a.revoke) {
      auto before = s->FindApproval(c.hash, nullptr);
      ok = s->Revoke(c.hash, a.user, &error);
      Audit(s.get(), err, a.user, role, action, c.id.empty() && before ? before->chart_id : c.id,
            one, before ? Json{{"user", before->user}, {"meaning", before->meaning}} : Json(),
            nullptr, ok, ok ? 200 : 404, ok ? "approval revoked" : error, a.reason);
      if (ok) out << "revoked the approval of " << (c.id.empty() && before ? before->chart_id : c.id)
                  << " (" << c.hash << ")\n";
    } else {
      store::Approval ap;
      ap.chart_hash = c.hash;
      ap.chart_id = c.id;
      ap.user = a.user;
      ap.time = store::WallNow();
      ap.meaning = a.meaning;
      ok = s->Approve(ap, &error);
      Audit(s.get(), err, a.user, role, action, c.id, one, nullptr, c.hash, ok, ok ? 200 : 500,
            ok ? "chart approved" : error, a.reason);
      if (ok) out << "approved " << c.id << " (" << c.hash << ") by " << a.user << ": "
                  << a.meaning << "\n";
    }
    if (!ok) {
      ++failures;
      err << "gradeflow approve: " << (c.path.empty() ? c.hash : c.path) << ": " << error << "\n";
    }
  }
  return failures ? kRefused : kOk;
}

}  // namespace

void AddRecordsCommands(CLI::App* app, RecordsArgs* a) {
  auto store_options = [a](CLI::App* c) {
    c->add_option("--store", a->store, "Records database (SQLite)")->required();
    c->add_option("--key", a->key, "Audit key file (default: the database path + \".key\")");
  };
  a->users = app->add_subcommand("users", "User accounts and API keys (docs/records.md)");
  a->users->require_subcommand(1);
  a->users_add = a->users->add_subcommand("add", "Add a user (password from --password-file or the terminal)");
  a->users_add->add_option("name", a->name, "User name: 1-64 of a-z 0-9 _ . -")->required();
  a->users_add->add_option("--role", a->role, "viewer, operator, engineer or admin")->required();
  a->users_add->add_option("--password-file", a->password_file, "Read the password from the file's first line");
  store_options(a->users_add);
  a->users_add->add_flag("--init", a->init,
                         "Create a new, empty store although its key file exists (docs/records.md)");
  a->users_list = a->users->add_subcommand("list", "List the users");
  a->users_list->add_flag("--json", a->json, "Print JSON");
  store_options(a->users_list);
  a->users_passwd = a->users->add_subcommand("passwd", "Set a user's password");
  a->users_passwd->add_option("name", a->name, "User name")->required();
  a->users_passwd->add_option("--password-file", a->password_file, "Read the password from the file's first line");
  store_options(a->users_passwd);
  a->users_role = a->users->add_subcommand("role", "Change a user's role");
  a->users_role->add_option("name", a->name, "User name")->required();
  a->users_role->add_option("--role", a->role, "viewer, operator, engineer or admin")->required();
  store_options(a->users_role);
  a->users_disable = a->users->add_subcommand("disable", "Disable a user (ends their sessions)");
  a->users_disable->add_option("name", a->name, "User name")->required();
  store_options(a->users_disable);
  a->users_enable = a->users->add_subcommand("enable", "Enable a disabled user");
  a->users_enable->add_option("name", a->name, "User name")->required();
  store_options(a->users_enable);
  a->users_key = a->users->add_subcommand("key", "API keys of plant systems");
  a->users_key->require_subcommand(1);
  a->key_add = a->users_key->add_subcommand("add", "Create an API key; prints the full key once on stdout");
  a->key_add->add_option("--name", a->key_name, "What system uses the key")->required();
  a->key_add->add_option("--role", a->role, "viewer, operator, engineer or admin")->required();
  store_options(a->key_add);
  a->key_list = a->users_key->add_subcommand("list", "List the API keys (never their secrets)");
  a->key_list->add_flag("--json", a->json, "Print JSON");
  store_options(a->key_list);
  a->key_revoke = a->users_key->add_subcommand("revoke", "Revoke an API key");
  a->key_revoke->add_option("id", a->key_id, "The key's id (k_...)")->required();
  store_options(a->key_revoke);

  a->audit = app->add_subcommand("audit", "Verify and export the audit trail (docs/records.md)");
  a->audit->require_subcommand(1);
  a->audit_verify = a->audit->add_subcommand("verify", "Check the HMAC chain: exit 0 intact, 1 broken");
  store_options(a->audit_verify);
  a->audit_export = a->audit->add_subcommand("export", "Export audit entries (CSV or JSON)");
  store_options(a->audit_export);
  a->audit_export->add_option("--since", a->since, "From this time (UTC ISO 8601 or Unix s)");
  a->audit_export->add_option("--until", a->until, "Up to this time (UTC ISO 8601 or Unix s)");
  a->audit_export->add_option("--format", a->format, "csv (RFC 4180, with a header) or json")
      ->check(CLI::IsMember({"csv", "json"}))->capture_default_str();
  a->audit_export->add_option("-o,--output", a->output, "Write to this file (default stdout)");

  a->approve = app->add_subcommand(
      "approve", "Approve charts for operation, signed with the engineer's password");
  a->approve->add_option("charts", a->charts, "Chart XML files (chart id = file name without .xml)");
  a->approve->add_option("--library", a->library, "Every chart (*.xml) of this library folder");
  store_options(a->approve);
  a->approve->add_option("--user", a->user, "The engineer (or admin) who signs");
  a->approve->add_option("--password-file", a->password_file, "Read the password from the file's first line");
  a->approve->add_option("--meaning", a->meaning, "The signature's meaning")->capture_default_str();
  a->approve->add_option("--reason", a->reason, "A reason, recorded in the audit trail");
  auto* list = a->approve->add_flag("--list", a->list, "List the approvals");
  a->approve->add_flag("--json", a->json, "With --list: print JSON");
  auto* revoke = a->approve->add_flag("--revoke", a->revoke, "Revoke the approvals of the charts");
  a->approve->add_option("--hash", a->hashes, "With --revoke: a chart content hash (repeatable)")
      ->needs(revoke);
  list->excludes(revoke);
}

int RecordsCommand(const RecordsArgs& a, std::ostream& out, std::ostream& err) {
  if (a.users && *a.users) return UsersCommand(a, out, err);
  if (a.audit && *a.audit) return AuditCommand(a, out, err);
  if (a.approve && *a.approve) return ApproveCommand(a, out, err);
  return -1;
}

}  // namespace gradeflow::cli
