#pragma once
// A Server on a free 127.0.0.1 port for the duration of a test, and an httplib client of it.

#include <httplib.h>

#include <memory>
#include <string>
#include <thread>

#include "platoon/explorer/server.h"

namespace platoon::explorer::testing {

class TestServer {
 public:
  explicit TestServer(ServerOptions options = {}) {
    options.host = "127.0.0.1";
    options.port = 0;
    server_ = std::make_unique<Server>(options);
    port_ = server_->Bind();
    thread_ = std::thread([this] { server_->Serve(); });
  }
  ~TestServer() {
    server_->Stop();
    thread_.join();
  }
  TestServer(const TestServer&) = delete;
  TestServer& operator=(const TestServer&) = delete;

  int port() const { return port_; }
  // A client with generous timeouts: the sanitizer build is slow.
  httplib::Client Client() const {
    httplib::Client client("127.0.0.1", port_);
    client.set_connection_timeout(10, 0);
    client.set_read_timeout(120, 0);
    return client;
  }

 private:
  std::unique_ptr<Server> server_;
  std::thread thread_;
  int port_ = 0;
};

}  // namespace platoon::explorer::testing
