#include "cli/serve_cli.h"

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <pthread.h>

#include "cli/headless.h"
#include "host/host.h"
#include "io/modbus_map.h"
#include "store/recorder.h"
#include "store/store.h"
#include "web/modbus_gateway.h"
#include "web/server.h"

namespace gradeflow::cli {

/// `serve` exit code: the store's recovery journal does not fit this server (docs/recovery.md).
constexpr int kExitJournalRefused = 6;

CLI::App* AddServeCommand(CLI::App* app, ServeArgs* a) {
  auto* s = app->add_subcommand("serve", "Run the plant live and serve the operator interface and REST API");
  AddPlantOptions(s, &a->plant, true)->required();
  s->add_option("--library", a->library, "Grade-change library folder (its *.xml charts)");
  s->add_option("--chart", a->charts, "More chart files to offer (repeatable)");
  s->add_option("--bind", a->bind, "Address to listen on")->capture_default_str();
  s->add_option("--port", a->port, "Port (0: any free port)")->capture_default_str();
  s->add_option("--speed", a->speed, "Plant seconds per wall-clock second")
      ->check(CLI::PositiveNumber)->capture_default_str();
  s->add_option("--period", a->period, "Base scan period (s)")->check(CLI::PositiveNumber)
      ->capture_default_str();
  s->add_option("--threads", a->threads, "I/O threads")->check(CLI::Range(1, 64))->capture_default_str();
  s->add_flag("--realtime", a->realtime, "Run the control loop with SCHED_FIFO if permitted");
  s->add_option("--static", a->static_dir, "Browser files (default: web/static)");
  s->add_option("--deviation-band", a->deviation_band,
                "Deviation alarm: |level - predicted| beyond this (pv unit)")
      ->check(CLI::PositiveNumber)->capture_default_str();
  s->add_option("--write-rate", a->write_rate, "State-changing requests per second per client (0: no limit)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  s->add_option("--read-rate", a->read_rate, "Read requests per second per client (0: no limit)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  s->add_option("--store", a->store,
                "Durable records database (audit trail, runs, recovery journal, users); "
                "turns access control on");
  s->add_option("--audit-key", a->audit_key, "Audit HMAC key file (default: the store file + .key)");
  s->add_option("--tls-cert", a->tls_cert, "TLS certificate chain (PEM): serve HTTPS and WSS")
      ->check(CLI::ExistingFile);
  s->add_option("--tls-key", a->tls_key, "TLS private key (PEM), with --tls-cert")->check(CLI::ExistingFile);
  s->add_flag("--init", a->init_store,
              "With --store: create a new, empty store although its audit key file exists "
              "(a missing or empty database beside its key is refused otherwise)");
  s->add_option("--allow-host", a->allow_hosts,
                "Another host name the server answers to (the Host header; repeatable). Loopback "
                "names and the address it is reached at are always accepted")
      ->type_name("NAME");
  s->add_option("--max-connections", a->max_connections, "Open connections at most")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 20))->capture_default_str();
  s->add_option("--max-connections-per-address", a->max_connections_per_address,
                "Open connections from one client address at most")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 20))->capture_default_str();
  s->add_option("--request-timeout", a->request_timeout,
                "Seconds a new connection has to send its first request")
      ->check(CLI::Range(1, 3600))->capture_default_str();
  auto* io = s->add_option("--io", a->io,
                           "Field I/O: the plant is a device (modbus: Modbus TCP, docs/io.md); --plant "
                           "then names its model (grades, loops)");
  s->add_option("--map", a->io_map, "With --io: the device and its registers (JSON, docs/io.md)")->needs(io);
  io->needs(s->get_option("--map"));
  auto* listen = s->add_option("--modbus-listen", a->modbus_listen,
                               "A Modbus TCP server for a SCADA on ADDRESS:PORT (e.g. 127.0.0.1:1502; docs/io.md)");
  s->add_option("--modbus-map", a->modbus_map,
                "With --modbus-listen: the tags and run state it exposes, and whom writes are made as (JSON)")
      ->needs(listen);
  listen->needs(s->get_option("--modbus-map"));
  s->add_flag("--discard-journal", a->discard_journal,
              "Discard a recovery journal that does not fit (recorded in the audit trail)");
  return s;
}

int ServeCommand(const ServeArgs& a) {
  // SIGINT and SIGTERM are waited for by this thread only: block them before threads start.
  sigset_t sigs;
  sigemptyset(&sigs);
  sigaddset(&sigs, SIGINT);
  sigaddset(&sigs, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &sigs, nullptr);

  // Durable records: opened first, closed last (the host and the server point into them).
  std::unique_ptr<store::Store> records;
  std::unique_ptr<store::Recorder> recorder;
  if (!a.store.empty()) {
    store::StoreOptions sto;
    sto.path = a.store;
    sto.key_file = a.audit_key.empty() ? a.store + ".key" : a.audit_key;
    sto.init = a.init_store;
    std::string why;
    records = store::Store::Open(sto, &why);
    if (!records) {
      std::cerr << "gradeflow serve: --store " << a.store << ": " << why << "\n";
      return kExitInvalidInput;
    }
    recorder = std::make_unique<store::Recorder>(records.get());
  }
  host::HostOptions ho;
  if (!a.io.empty()) {
    if (a.io != "modbus") {
      std::cerr << "gradeflow serve: --io " << a.io << ": the only field I/O is \"modbus\" (Modbus TCP)\n";
      return kExitUsage;
    }
    io::ModbusMap map;
    std::vector<std::string> errors;
    if (!io::LoadModbusMap(a.io_map, io::MapRole::kClient, &map, &errors)) {
      for (const auto& e : errors) std::cerr << "gradeflow serve: " << e << "\n";
      return kExitInvalidInput;
    }
    ho.field = std::move(map);
  }
  ho.store = records.get();
  ho.recorder = recorder.get();
  ho.plant = a.plant;
  ho.period = a.period;
  ho.speed = a.speed;
  ho.realtime = a.realtime;
  ho.deviation_band = a.deviation_band;
  std::vector<std::string> errors;
  auto h = host::Host::Create(ho, &errors);
  if (!h) {
    for (const auto& e : errors) std::cerr << "gradeflow serve: " << e << "\n";
    return kExitInvalidInput;
  }
  for (const auto& e : errors) std::cerr << "gradeflow serve: " << e << "\n";
  std::vector<std::string> warnings;
  h->SetLibrary(host::LibrarySource::Load(a.library, a.charts, h->Catalog(), &warnings));
  for (const auto& w : warnings) std::cerr << "gradeflow serve: " << w << "\n";
  const host::RecoveryReport recovery = h->Recover(a.discard_journal);
  for (const auto& m : recovery.messages) std::cerr << "gradeflow serve: " << m << "\n";
  if (!recovery.ok) return kExitJournalRefused;

  web::ServerOptions so;
  so.bind = a.bind;
  so.port = a.port;
  so.threads = a.threads;
  so.api.write_rate = a.write_rate;
  so.api.write_burst = 2 * a.write_rate;
  so.api.read_rate = a.read_rate;
  so.api.read_burst = 2 * a.read_rate;
  so.tls_cert = a.tls_cert;
  so.allow_hosts = a.allow_hosts;
  so.max_connections = a.max_connections;
  so.max_connections_per_address = a.max_connections_per_address;
  so.request_seconds = a.request_timeout;
  so.tls_key = a.tls_key;
  so.api.store = records.get();
  so.api.recorder = recorder.get();
  std::string static_dir = a.static_dir;
  if (static_dir.empty()) {
    static_dir = "web/static";
#ifdef GRADEFLOW_SOURCE_DIR
    if (!std::filesystem::is_directory(static_dir)) static_dir = GRADEFLOW_SOURCE_DIR "/web/static";
#endif
  }
  if (!std::filesystem::is_directory(static_dir))
    std::cerr << "gradeflow serve: " << static_dir << ": no such folder; no browser files are served\n";
  so.api.static_dir = static_dir;

  std::string listen_address;
  int listen_port = 0;
  io::ModbusMap scada_map;
  if (!a.modbus_listen.empty()) {
    if (!io::ParseListenAddress(a.modbus_listen, &listen_address, &listen_port)) {
      std::cerr << "gradeflow serve: --modbus-listen " << a.modbus_listen << ": expected ADDRESS:PORT (e.g. 127.0.0.1:1502)\n";
      return kExitUsage;
    }
    const bool loopback = listen_address == "localhost" || listen_address == "::1" || listen_address.rfind("127.", 0) == 0;
    if (!records && !loopback) {
      std::cerr << "gradeflow serve: --modbus-listen " << a.modbus_listen
                << ": access control is off (no --store), so the Modbus server listens only on loopback "
                   "(127.0.0.1); give --store to serve a SCADA on another host\n";
      return kExitUsage;
    }
    std::vector<std::string> map_errors;
    if (!io::LoadModbusMap(a.modbus_map, io::MapRole::kServer, &scada_map, &map_errors)) {
      for (const auto& e : map_errors) std::cerr << "gradeflow serve: " << e << "\n";
      return kExitInvalidInput;
    }
  }

  h->Start();
  std::unique_ptr<web::ModbusGateway> gateway;
  if (!a.modbus_listen.empty()) {
    web::ModbusGateway::Options go;
    go.address = listen_address;
    go.port = listen_port;
    go.map = std::move(scada_map);
    go.store = records.get();
    go.recorder = recorder.get();
    go.reply_timeout = std::max(2.0, 5 * a.period / a.speed + 1.0);
    go.write_rate = a.write_rate;
    go.write_burst = 2 * a.write_rate;
    std::vector<std::string> gateway_errors;
    gateway = web::ModbusGateway::Start(h.get(), std::move(go), &gateway_errors);
    if (!gateway) {
      for (const auto& e : gateway_errors) std::cerr << "gradeflow serve: --modbus-map " << a.modbus_map << ": " << e << "\n";
      h->Stop();
      return kExitInvalidInput;
    }
    std::cerr << "gradeflow serve: Modbus TCP server for SCADA on " << listen_address << ":" << gateway->port() << "\n";
  }
  web::Server server(h.get(), so);
  std::string why;
  if (!server.Start(&why)) {
    std::cerr << "gradeflow serve: " << why << "\n";
    gateway.reset();
    h->Stop();
    return kExitInvalidInput;
  }
  const host::PlantView& pv = h->plant_view();
  std::cout << "gradeflow serve: " << pv.plant << " (" << pv.config << ") "
            << (h->field_device().empty() ? "at grade " + pv.start_grade : "on the device " + h->field_device())
            << ", " << h->library().charts().size() << " chart(s), speed " << a.speed
            << (a.tls_cert.empty() ? "; http://" : "; https://") << a.bind << ":" << server.port() << "/"
            << (records ? "; access control on (log in)"
                        : "; access control off (no --store): every request acts as admin, loopback only")
            << std::endl;
  int sig = 0;
  sigwait(&sigs, &sig);
  std::cout << "gradeflow serve: stopping (signal " << sig << ")" << std::endl;
  server.Stop();
  gateway.reset();  // (its last writes are answered before the loop stops)
  h->Stop();
  if (recorder && !recorder->Flush())
    std::cerr << "gradeflow serve: the last records were not written: " << recorder->last_error() << "\n";
  return kExitOk;
}

}  // namespace gradeflow::cli
