// The server under concurrent and malformed requests, bounded in count and time: no crash, no
// wrong answer, and it keeps serving afterwards.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "explorer_test_server.h"

namespace platoon::explorer {
namespace {

using testing::TestServer;

// Writes `bytes` on a raw connection and reads whatever comes back (bounded by a timeout).
void SendRaw(int port, const std::string& bytes) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  timeval timeout{2, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0) {
    (void)!::write(fd, bytes.data(), bytes.size());
    ::shutdown(fd, SHUT_WR);
    char buffer[4096];
    while (::read(fd, buffer, sizeof buffer) > 0) {
    }
  }
  ::close(fd);
}

TEST(ExplorerStressTest, ConcurrentAndMalformedRequestsLeaveItServing) {
  TestServer server;
  constexpr int kThreads = 6;
  constexpr int kRounds = 12;
  std::atomic<int> wrong{0};
  std::vector<std::thread> threads;
  const auto start = std::chrono::steady_clock::now();
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      httplib::Client client = server.Client();
      for (int r = 0; r < kRounds; ++r) {
        switch ((t + r) % 6) {
          case 0: {  // a valid request: the same answer every time
            const auto res = client.Get("/api/waves?n=40&rho-v=0.4");
            if (!res || res->status != 200 ||
                nlohmann::json::parse(res->body)["n"] != 40) {
              ++wrong;
            }
            break;
          }
          case 1: {  // bad values
            const auto res = client.Get("/api/stability?n=-3&rho-x=x%00y");
            if (!res || res->status != 400) ++wrong;
            break;
          }
          case 2: {  // malformed JSON bodies, of every kind
            const auto res = client.Post("/api/simulate", "[1, 2", "application/json");
            if (!res || res->status != 400) ++wrong;
            const auto array = client.Post("/api/simulate", "[1, 2]", "application/json");
            if (!array || array->status != 400) ++wrong;
            break;
          }
          case 3:  // not HTTP at all
            SendRaw(server.port(), std::string("\x16\x03\x01\x02\x00garbage\r\n\r\n", 16));
            break;
          case 4:  // a request line and headers cut short, and an absurd Content-Length
            SendRaw(server.port(), "GET /api/waves?n=5 HTTP/1.1\r\nHost: 127.0.0.1\r\n");
            SendRaw(server.port(),
                    "POST /api/waves HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: "
                    "99999999999\r\n\r\n{}");
            break;
          case 5: {  // a small simulation beside the others; cancelled ones are fine
            const auto res = client.Get("/api/simulate?n=30&t-end=30&dt=1");
            if (!res || (res->status != 200 && res->status != 409)) ++wrong;
            break;
          }
        }
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(wrong.load(), 0);
  // Bounded: the whole exchange is a few seconds even under the sanitizers.
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(120));
  httplib::Client client = server.Client();
  const auto after = client.Get("/api/stability?n=10&no-path");
  ASSERT_TRUE(after);
  EXPECT_EQ(after->status, 200);
}

}  // namespace
}  // namespace platoon::explorer
