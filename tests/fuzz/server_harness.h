#pragma once
// The fuzz targets' server: the real gradeflow server (web::Server: Beast listener, HTTP and
// WebSocket sessions, Api, access control) on a loopback port, with a real host (quadruple
// tank at grade A, engine, DCS, CVODES plant on its control-loop thread), a real store (SQLite,
// HMAC chain, Argon2id) and recorder in a temporary folder, and credentials made directly in
// the store: an engineer's session (cookie and CSRF token) and an admin's API key.
//
// Each input goes over its own TCP connection: the bytes are written as they are, the sending
// side is shut down, and the answer is read until the server closes. The process aborts (and
// libFuzzer keeps the input) when the server does not finish within kAnswerSeconds or stops
// answering a plain request afterwards; a crash of the server is a crash of this process.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "host/host.h"
#include "host/library_source.h"
#include "store/recorder.h"
#include "store/store.h"
#include "web/server.h"

namespace gradeflow::fuzz {

constexpr int kAnswerSeconds = 8;  // below run_fuzzers.sh's -timeout=10

[[noreturn]] inline void Fail(const char* target, const std::string& what) {
  std::fprintf(stderr, "%s: invariant failed: %s\n", target, what.c_str());
  std::abort();
}

class ServerHarness {
 public:
  /// The one server of the process (made at the first call; stopped at exit).
  static ServerHarness& Get(const char* target) {
    static ServerHarness* h = [target] {
      auto* p = new ServerHarness(target);
      std::atexit([] { Get("").Stop(); });
      return p;
    }();
    return *h;
  }

  const std::string& cookie() const { return cookie_; }
  const std::string& csrf() const { return csrf_; }
  const std::string& api_key() const { return api_key_; }

  /// Sends `bytes` on a new connection and reads until the server closes it. @returns what
  /// was read; aborts when the server does not finish in time.
  std::string Exchange(const std::string& bytes) {
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) Fail(target_, "socket()");
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port_);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (const int e = Connect(fd, a); e != 0) {
      ::close(fd);
      Fail(target_, std::string("the server does not accept connections any more: ") + std::strerror(e));
    }
    std::size_t sent = 0;
    while (sent < bytes.size()) {
      const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;  // the server closed early (it may refuse at the first bad byte)
      sent += static_cast<std::size_t>(n);
    }
    ::shutdown(fd, SHUT_WR);
    std::string out;
    char buf[65536];
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(kAnswerSeconds);
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
      if (left.count() <= 0) {
        ::close(fd);
        Fail(target_, "the server did not finish with the input within " + std::to_string(kAnswerSeconds) + " s");
      }
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;  // closed (or reset)
      if (out.size() < (1u << 20)) out.append(buf, static_cast<std::size_t>(n));
    }
    ::close(fd);
    return out;
  }

  /// A new session for the engineer (an input may have logged the last one out).
  void NewSession() {
    std::string error;
    auto s = store_->CreateSession("erin", 24 * 3600, &error);
    if (!s) Fail(target_, "session: " + error);
    cookie_ = "gradeflow_session=" + s->token;
    csrf_ = s->csrf;
  }

  /// Aborts unless the server answers a plain request (every `every` calls).
  void CheckAlive(int every) {
    if (++calls_ % every != 0) return;
    const std::string r =
        Exchange("GET /api/v1/session HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer " + api_key_ + "\r\n\r\n");
    if (r.rfind("HTTP/1.1 200", 0) != 0) Fail(target_, "the server stopped answering: " + r.substr(0, 200));
  }

 private:
  /// connect() that survives signals: libFuzzer's SIGALRM (its -timeout watchdog, every
  /// timeout/2+1 s, installed without SA_RESTART) can interrupt a blocking connect, which then
  /// goes on in the background; this waits for it. @returns 0 or the errno of the failure.
  static int Connect(int fd, const sockaddr_in& a) {
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0) return 0;
    if (errno != EINTR && errno != EINPROGRESS) return errno;
    for (;;) {
      pollfd p{fd, POLLOUT, 0};
      const int r = ::poll(&p, 1, kAnswerSeconds * 1000);
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) return r == 0 ? ETIMEDOUT : errno;
      int e = 0;
      socklen_t len = sizeof e;
      if (::getsockopt(fd, SOL_SOCKET, SO_ERROR, &e, &len) != 0) return errno;
      return e;
    }
  }

  explicit ServerHarness(const char* target) : target_(target) {
    std::error_code ec;
    const std::filesystem::path shm = "/dev/shm";
    const std::filesystem::path base = std::filesystem::is_directory(shm, ec) ? shm : std::filesystem::temp_directory_path();
    std::string tmpl = (base / "gradeflow-fuzz-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) Fail(target_, "mkdtemp");
    dir_ = tmpl;
    std::string error;
    store::StoreOptions so;
    so.path = (dir_ / "records.db").string();
    so.key_file = (dir_ / "records.key").string();
    so.synchronous_full = false;
    store_ = store::Store::Open(so, &error);
    if (!store_) Fail(target_, "store: " + error);
    if (!store_->AddUser("erin", store::Role::kEngineer, "erin-password", &error) ||
        !store_->AddUser("otto", store::Role::kOperator, "otto-password", &error))
      Fail(target_, "users: " + error);
    NewSession();
    if (!store_->CreateApiKey("fuzz", store::Role::kAdmin, &api_key_, &error)) Fail(target_, "API key: " + error);
    recorder_ = std::make_unique<store::Recorder>(store_.get());

    host::HostOptions ho;
    ho.plant.plant = "quadtank";
    ho.plant.grade = "A";
    ho.store = store_.get();
    ho.recorder = recorder_.get();
    std::vector<std::string> errors;
    host_ = host::Host::Create(ho, &errors);
    if (!host_) Fail(target_, "host: " + (errors.empty() ? std::string("?") : errors.front()));
    std::vector<std::string> warnings;
    host_->SetLibrary(host::LibrarySource::Load(
        dir_.string(), {std::string(GRADEFLOW_SOURCE_DIR) + "/examples/quadtank-a-to-b.xml"}, host_->Catalog(),
        &warnings));
    host_->Start();

    web::ServerOptions wo;
    wo.port = 0;
    wo.idle_seconds = 5;
    wo.api.write_rate = 0;
    wo.api.read_rate = 0;
    wo.api.store = store_.get();
    wo.api.recorder = recorder_.get();
    server_ = std::make_unique<web::Server>(host_.get(), wo);
    if (!server_->Start(&error)) Fail(target_, "server: " + error);
    port_ = server_->port();
  }

  void Stop() {
    if (server_) server_->Stop();
    if (host_) host_->Stop();
    server_.reset();
    host_.reset();
    recorder_.reset();
    store_.reset();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  const char* target_;
  std::filesystem::path dir_;
  std::unique_ptr<store::Store> store_;
  std::unique_ptr<store::Recorder> recorder_;
  std::unique_ptr<host::Host> host_;
  std::unique_ptr<web::Server> server_;
  unsigned short port_{0};
  std::string cookie_, csrf_, api_key_;
  long calls_{0};
};

}  // namespace gradeflow::fuzz
