// The JSON API over HTTP on a free port: every endpoint, the CLI's messages for bad input, the
// refusals (files, the compute budget), and the answers equal to the CLI's --json.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>
#include <cstdio>
#include <memory>
#include <string>

#include "explorer_test_server.h"

namespace platoon::explorer {
namespace {

using ::testing::HasSubstr;
using testing::TestServer;

nlohmann::json Body(const httplib::Result& res) {
  EXPECT_TRUE(res) << "no response";
  if (!res) return {};
  return nlohmann::json::parse(res->body);
}

// stdout and stderr of the CLI with `arguments` (an independent reference: another process that
// parses its options by CLI11).
std::string RunCli(const std::string& arguments) {
  const std::string command = std::string(PLATOON_CLI_PATH) + " " + arguments + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(command.c_str(), "r"), ::pclose);
  std::string out;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe.get())) out += buffer.data();
  return out;
}

class ExplorerApiTest : public ::testing::Test {
 protected:
  TestServer server;
  httplib::Client client = server.Client();
};

TEST_F(ExplorerApiTest, StabilityEqualsTheCliJson) {
  const auto res = client.Get("/api/stability?n=100&rho-v=0.45&no-path");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  const nlohmann::json api = nlohmann::json::parse(res->body);
  const nlohmann::json cli =
      nlohmann::json::parse(RunCli("stability --json --n 100 --rho-v 0.45 --no-path"));
  EXPECT_EQ(api, cli);
  EXPECT_EQ(api["stable_every_n"], true);
}

TEST_F(ExplorerApiTest, WavesEqualsTheCliJson) {
  const nlohmann::json api = Body(client.Get("/api/waves?n=250&rho_v=0.4&gx=6.2"));
  const nlohmann::json cli = nlohmann::json::parse(RunCli("waves --json --n 250 --rho-v 0.4 --gx 6.2"));
  EXPECT_EQ(api, cli);
  // eq. velc at a = 2, gx = 6.2, gv = 10, beta_v = 0.2: (2 +- sqrt(4 + 24.8)) / 4.
  EXPECT_NEAR(api["c_plus"].get<double>(), (2 + std::sqrt(28.8)) / 4, 1e-12);
}

TEST_F(ExplorerApiTest, PostBodyEqualsQuery) {
  const auto get = client.Get("/api/stability?n=50&rho-x=0.45&no-path");
  const auto post = client.Post("/api/stability", R"({"n": 50, "rho_x": 0.45, "no_path": true})",
                                "application/json");
  ASSERT_TRUE(get && post);
  EXPECT_EQ(post->status, 200);
  EXPECT_EQ(nlohmann::json::parse(get->body), nlohmann::json::parse(post->body));
}

TEST_F(ExplorerApiTest, SimulateReturnsTheSampledErrors) {
  const auto res = client.Get("/api/simulate?n=20&t-end=40&dt=1&vehicles=0,10,20");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  const nlohmann::json body = nlohmann::json::parse(res->body);
  EXPECT_EQ(body["t"].size(), 41u);
  EXPECT_EQ(body["vehicles"], nlohmann::json({0, 10, 20}));
  EXPECT_EQ(body["values"]["e"].size(), 41u * 3u);
  EXPECT_EQ(body["status"], "completed");
}

TEST_F(ExplorerApiTest, TransientFrequencyMapAndOptionsAnswer) {
  const nlohmann::json transient = Body(client.Get("/api/transient?n=50&amplitudes=2"));
  EXPECT_GT(transient["measured"]["half_period"].get<double>(), 0);
  EXPECT_GT(transient["predicted"]["half_period"].get<double>(), 0);
  const nlohmann::json bode =
      Body(client.Get("/api/frequency?n=30&output=gap&vehicles=1,30&omega=0.01:10:50"));
  EXPECT_EQ(bode["omega"].size(), 50u);
  EXPECT_EQ(bode["mag_db"].size(), 100u);
  EXPECT_TRUE(bode["local_string_stable"].contains("stable"));
  const nlohmann::json growth = Body(client.Get("/api/frequency?n-list=10,20,40"));
  EXPECT_EQ(growth["points"].size(), 3u);
  const nlohmann::json map =
      Body(client.Get("/api/map?n=20&rho-x-grid=0.4:0.6:3&rho-v-grid=0.3:0.5:5"));
  ASSERT_EQ(map["stable"].size(), 5u);
  EXPECT_EQ(map["stable"][0].size(), 3u);
  // (rho_x, rho_v) = (0.5, 0.45), the middle column of the fourth row: the Theorem holds.
  EXPECT_EQ(map["stable"][3][1], true);
  EXPECT_EQ(map["stable_every_n"][3][1], true);
  // Off rho_x = 1/2 the Theorem fails; this N's poles are the CLI's.
  EXPECT_EQ(map["stable_every_n"][3][0], false);
  const nlohmann::json point =
      nlohmann::json::parse(RunCli("stability --json --n 20 --rho-x 0.4 --rho-v 0.45 --no-path"));
  EXPECT_EQ(map["stable_this_n"][3][0], point["stable_this_n"]);
  const nlohmann::json options = Body(client.Get("/api/options"));
  EXPECT_FALSE(options["stability"].empty());
  for (const auto& o : options["simulate"]) EXPECT_NE(o["name"], "out");
}

TEST_F(ExplorerApiTest, BadInputIsA400WithTheCliMessage) {
  const auto res = client.Get("/api/stability?n=abc");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400);
  const std::string message = nlohmann::json::parse(res->body)["error"];
  EXPECT_EQ(message, "n = \"abc\" is invalid: must be an integer");
  EXPECT_THAT(RunCli("stability --n abc"), HasSubstr(message));
  const auto rho = client.Get("/api/waves?rho-v=nan");
  ASSERT_TRUE(rho);
  EXPECT_EQ(rho->status, 400);
  EXPECT_THAT(RunCli("waves --rho-v nan"),
              HasSubstr(nlohmann::json::parse(rho->body)["error"].get<std::string>()));
  const auto unknown = client.Get("/api/stability?bogus=1");
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->status, 400);
  EXPECT_THAT(unknown->body, HasSubstr("unknown option \\\"bogus\\\": the options are"));
  const auto endpoint = client.Get("/api/nothing");
  ASSERT_TRUE(endpoint);
  EXPECT_EQ(endpoint->status, 404);
  const auto json = client.Post("/api/stability", "{not json", "application/json");
  ASSERT_TRUE(json);
  EXPECT_EQ(json->status, 400);
}

TEST_F(ExplorerApiTest, OptionsNamingFilesAreRefused) {
  for (const char* query :
       {"/api/simulate?out=/tmp/explorer-test.csv", "/api/frequency?plot=/tmp/x.png",
        "/api/stability?vehicle-params=/etc/passwd", "/api/simulate?scenario_file=/etc/passwd",
        "/api/waves?out=x.csv"}) {
    const auto res = client.Get(query);
    ASSERT_TRUE(res) << query;
    EXPECT_EQ(res->status, 400) << query;
    EXPECT_THAT(res->body, HasSubstr("reads and writes no files")) << query;
  }
}

TEST_F(ExplorerApiTest, TheComputeBudgetIsA400WithTheReason) {
  const struct {
    const char* query;
    const char* reason;
  } cases[] = {
      {"/api/stability?n=10001", "n = 10001 is invalid: the explorer computes at most N = 10000"},
      {"/api/simulate?t-end=1e6", "t_end = 1000000 is invalid"},
      {"/api/simulate?n=10000&dt=0.01&t-end=100", "values per request"},
      // Refused before the list is expanded: a billion sizes allocate nothing.
      {"/api/frequency?n-list=1:10:1000000000", "at most 16 sizes"},
      {"/api/frequency?omega=0.1:10:100000000", "at most 4000 points"},
      {"/api/map?rho-x-grid=0:1:1000", "COUNT must be a whole number in [2, 41]"},
      {"/api/stability?n=2000&dense-spectrum", "dense path spectrum"},
      {"/api/transient?horizon=1e9", "horizon = 1000000000 is invalid"},
  };
  for (const auto& c : cases) {
    const auto res = client.Get(c.query);
    ASSERT_TRUE(res) << c.query;
    EXPECT_EQ(res->status, 400) << c.query;
    EXPECT_THAT(res->body, HasSubstr(c.reason)) << c.query;
  }
  std::string many = "/api/waves?";
  // Distinct pairs: httplib drops repeated identical ones.
  for (int i = 1; i <= 70; ++i) many += "n=" + std::to_string(i) + "&";
  const auto res = client.Get(many);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400);
  EXPECT_THAT(res->body, HasSubstr("at most 64 options"));
  const std::string body = "{\"n\": \"" + std::string(70 * 1024, '1') + "\"}";
  const auto big = client.Post("/api/waves", body, "application/json");
  ASSERT_TRUE(big);
  EXPECT_EQ(big->status, 400);
  EXPECT_THAT(big->body, HasSubstr("bytes per request"));
}

TEST_F(ExplorerApiTest, OnlyTheEmbeddedFilesAreServed) {
  const auto index = client.Get("/");
  ASSERT_TRUE(index);
  EXPECT_EQ(index->status, 200);
  EXPECT_THAT(index->body, HasSubstr("<title>platoon explore</title>"));
  EXPECT_EQ(index->get_header_value("Content-Type"), "text/html; charset=utf-8");
  const auto uplot = client.Get("/uPlot.iife.min.js");
  ASSERT_TRUE(uplot);
  EXPECT_EQ(uplot->status, 200);
  EXPECT_THAT(uplot->body, HasSubstr("uPlot"));
  for (const char* path : {"/../../../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd", "/etc/passwd",
                           "/index.html/../../../etc/passwd", "/..%2f..%2fetc%2fpasswd",
                           "//etc/passwd", "/CMakeLists.txt", "/web/index.html"}) {
    const auto res = client.Get(path);
    ASSERT_TRUE(res) << path;
    EXPECT_EQ(res->status, 404) << path;
    EXPECT_THAT(res->body, ::testing::Not(HasSubstr("root:"))) << path;
  }
}

TEST_F(ExplorerApiTest, ForeignOriginsAndHostsAreRefusedWithoutCors) {
  const auto foreign = client.Get("/api/waves", {{"Origin", "http://evil.example"}});
  ASSERT_TRUE(foreign);
  EXPECT_EQ(foreign->status, 403);
  const std::string self = "http://127.0.0.1:" + std::to_string(server.port());
  const auto same = client.Get("/api/waves", {{"Origin", self}});
  ASSERT_TRUE(same);
  EXPECT_EQ(same->status, 200);
  EXPECT_FALSE(same->has_header("Access-Control-Allow-Origin"));
  // DNS rebinding: a foreign name that resolves to 127.0.0.1.
  const auto rebound = client.Get("/api/waves", {{"Host", "evil.example:80"}});
  ASSERT_TRUE(rebound);
  EXPECT_EQ(rebound->status, 403);
}

TEST_F(ExplorerApiTest, ANewerRequestCancelsTheRunningOne) {
  // A map of 41 x 41 points at N = 10^4 takes many seconds; the newer map of the same client
  // stops it at its next point.
  int slow_status = 0;
  std::string slow_body;
  std::thread first([this, &slow_status, &slow_body] {
    httplib::Client c = server.Client();
    const auto res = c.Get("/api/map?n=10000&rho-x-grid=0:1:41&rho-v-grid=0:1:41&client=test");
    if (res) {
      slow_status = res->status;
      slow_body = res->body;
    }
  });
  // Newer requests until the slow one answers, so that the test does not depend on which of
  // them the server saw first.
  std::atomic<bool> done{false};
  int newer_status = 0;
  std::thread second([this, &newer_status, &done] {
    httplib::Client c = server.Client();
    for (int i = 0; i < 200 && !done; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      const auto res = c.Get("/api/map?n=5&rho-x-grid=0:1:2&rho-v-grid=0:1:2&client=test");
      newer_status = res ? res->status : -1;
    }
  });
  first.join();
  done = true;
  second.join();
  EXPECT_EQ(newer_status, 200);
  EXPECT_EQ(slow_status, 409);
  EXPECT_THAT(slow_body, HasSubstr("cancelled"));
}

TEST(ExplorerServerTest, APortInUseIsBadInput) {
  TestServer first;
  ServerOptions options;
  options.port = first.port();
  Server second(options);
  EXPECT_THROW(second.Bind(), std::invalid_argument);
}

}  // namespace
}  // namespace platoon::explorer
