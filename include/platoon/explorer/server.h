#pragma once
// The HTTP server of `platoon explore` (cpp-httplib): the embedded page at / and the JSON API
// (explorer/api.h) at /api/<endpoint>, by GET (query) or POST (a JSON object body).
//
// It serves only the files embedded at build time (web/), refuses requests from a foreign
// Origin and, bound to a loopback address, a Host that is not one (DNS rebinding), sends no
// CORS headers, caps the body size, and cancels a client's running computation of an endpoint
// when the client asks that endpoint again (the `client` parameter names the client; without
// it the connection does).

#include <memory>
#include <string>

#include "platoon/explorer/api.h"

namespace platoon::explorer {

struct ServerOptions {
  std::string host = "127.0.0.1";
  int port = 8350;  // 0: any free port
  int threads = 8;  // requests served at once
  Limits limits;
};

class Server {
 public:
  explicit Server(ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Binds host:port and returns the port bound (the free one chosen for port 0); throws
  // std::invalid_argument "port = <port> is invalid: ..." when it cannot.
  int Bind();
  // Serves until Stop(); Bind() first.
  void Serve();
  // Ends Serve() and cancels the running computations; safe from any thread, not from a
  // signal handler.
  void Stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace platoon::explorer
