#pragma once
// Shared fixture of the web tests: a real host (quadruple tank at grade A, real engine, DCS and
// CVODES plant) running its control loop, with the example chart and a supervision test chart.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>
#include <memory>
#include <string>
#include <thread>

#include "host/host.h"
#include "web/api.h"

namespace gradeflow::web::testing {

/// A chart on the plant's tags whose first step has a 0.5 s supervision time and waits for
/// LC2.ff > 100 (never), so its alarm is raised and stays until acknowledged.
inline const char* kSupervisionChart = R"(<?xml version="1.0" encoding="UTF-8"?>
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="supervision test">
  <metadata><grades from="A" to="A"/><parameterization>none</parameterization><cost>0</cost></metadata>
  <step id="Wait" initial="true" max-time="0.5"/>
  <transition id="never" from="Wait" to="Done" condition="LC2.ff &gt; 100"/>
  <step id="Done"/>
</chart>
)";

class HostFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("gradeflow-web-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    std::ofstream(dir_ / "supervision.xml") << kSupervisionChart;
    host::HostOptions ho;
    ho.plant.plant = "quadtank";
    ho.plant.grade = "A";
    ho.speed = speed_;
    ho.publish_every = 0.01;
    ho.deviation_band = band_;
    std::vector<std::string> errors;
    host_ = host::Host::Create(ho, &errors);
    ASSERT_NE(host_, nullptr) << (errors.empty() ? "" : errors.front());
    std::vector<std::string> warnings;
    host_->SetLibrary(host::LibrarySource::Load(
        dir_.string(), {std::string(GRADEFLOW_SOURCE_DIR) + "/examples/quadtank-a-to-b.xml"},
        host_->Catalog(), &warnings));
    ASSERT_EQ(host_->library().charts().size(), 2u);
    host_->Start();
    ApiOptions ao;
    ao.static_dir = (dir_ / "static").string();
    std::filesystem::create_directories(dir_ / "static" / "sub");
    std::ofstream(dir_ / "static" / "index.html") << "<!doctype html><title>t</title>";
    std::ofstream(dir_ / "static" / "app.js") << "export {};";
    std::ofstream(dir_ / "static" / "sub" / "s.css") << "body{}";
    std::ofstream(dir_ / "secret.txt") << "TOP-SECRET-CONTENT";
    ao.write_rate = 0;  // the rate-limit test makes its own Api
    ao.read_rate = 0;
    api_ = std::make_unique<Api>(host_.get(), ao);
  }
  void TearDown() override {
    if (host_) host_->Stop();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  HttpResponse Call(Api& api, const std::string& method, const std::string& target,
                    const std::string& body = "", const std::string& ct = "application/json") {
    HttpRequest r;
    r.method = method;
    r.target = target;
    r.body = body;
    r.content_type = body.empty() && method == "GET" ? "" : ct;
    r.client = "127.0.0.1";
    auto p = std::make_shared<std::promise<HttpResponse>>();
    auto f = p->get_future();
    api.Handle(r, [p](HttpResponse resp) { p->set_value(std::move(resp)); });
    EXPECT_EQ(f.wait_for(std::chrono::seconds(10)), std::future_status::ready) << method << " " << target;
    return f.get();
  }
  HttpResponse Call(const std::string& method, const std::string& target, const std::string& body = "",
                    const std::string& ct = "application/json") {
    return Call(*api_, method, target, body, ct);
  }
  static Json Body(const HttpResponse& r) { return Json::parse(r.body); }
  /// One field of a response body, by value (safe in a range-for).
  static Json Field(const HttpResponse& r, const char* key) { return Json::parse(r.body)[key]; }

  /// Waits (up to `seconds` of wall time) until pred() holds.
  template <class F>
  bool WaitFor(F pred, double seconds = 10) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      if (pred()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return pred();
  }

  double speed_{20};
  double band_{1.0};
  std::filesystem::path dir_;
  std::unique_ptr<host::Host> host_;
  std::unique_ptr<Api> api_;
};

}  // namespace gradeflow::web::testing
