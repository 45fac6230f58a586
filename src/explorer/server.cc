// The HTTP side of the explorer: routes, the embedded files, the refusals of foreign origins and
// hosts, and the cancellation of superseded computations.

#include "platoon/explorer/server.h"

#include <fmt/format.h>
#include <httplib.h>

#include <sys/socket.h>

#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

#include "assets.h"

namespace platoon::explorer {
namespace {

// The latest request per client and endpoint: a request runs while it is the latest one, so a
// slider dragged across ten values leaves one computation running, not ten queued.
class Generations {
 public:
  std::uint64_t Begin(const std::string& key) {
    const std::lock_guard<std::mutex> lock(mutex_);
    return ++latest_[key];
  }
  bool Current(const std::string& key, std::uint64_t generation) {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto found = latest_.find(key);
    return found != latest_.end() && found->second == generation;
  }
  // Forgets the key when its latest request is done, so that the table holds only the running
  // requests (a client per connection would otherwise grow it without bound).
  void End(const std::string& key, std::uint64_t generation) {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto found = latest_.find(key);
    if (found != latest_.end() && found->second == generation) latest_.erase(found);
  }

 private:
  std::mutex mutex_;
  std::map<std::string, std::uint64_t> latest_;
};

bool IsLoopback(const std::string& host) {
  return host == "127.0.0.1" || host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

// The host part of a Host header ("127.0.0.1:8350", "[::1]:8350", "localhost").
std::string HostName(const std::string& header) {
  if (!header.empty() && header.front() == '[') {
    const auto close = header.find(']');
    return close == std::string::npos ? header : header.substr(1, close - 1);
  }
  return header.substr(0, header.find(':'));
}

void SendJson(httplib::Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  // Replacing what JSON cannot hold in a double (NaN, inf) by null instead of failing.
  res.set_content(body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace),
                  "application/json");
}

}  // namespace

struct Server::Impl {
  ServerOptions options;
  httplib::Server http;
  Generations generations;
  std::atomic<bool> stopping{false};
  std::atomic<bool> serving{false};
  int port = -1;

  void Api(const httplib::Request& req, httplib::Response& res) {
    const std::string endpoint = req.matches[1];
    Parameters parameters;
    if (req.method == "POST") {
      if (req.body.size() > options.limits.max_body) {
        SendJson(res, 400,
                 {{"error", fmt::format("body = ({} bytes) is invalid: the explorer takes at most "
                                        "{} bytes per request",
                                        req.body.size(), options.limits.max_body)}});
        return;
      }
      const nlohmann::json body = nlohmann::json::parse(req.body, nullptr, false);
      if (!body.is_object()) {
        SendJson(res, 400, {{"error", "body is invalid: must be a JSON object of options"}});
        return;
      }
      for (const auto& [name, value] : body.items()) {
        // A list is a repeated option or a comma list, as Python's keywords are.
        if (value.is_array()) {
          std::string joined;
          for (const auto& item : value) {
            if (!joined.empty()) joined += ',';
            joined += item.is_string() ? item.get<std::string>() : item.dump();
          }
          parameters.emplace_back(name, joined);
        } else {
          parameters.emplace_back(name, value.is_string() ? value.get<std::string>() : value.dump());
        }
      }
    } else {
      for (const auto& [name, value] : req.params) parameters.emplace_back(name, value);
    }
    const auto client = req.params.find("client");
    // Without a client name, the connection is the client: two programs on one machine (one
    // address) must not cancel each other.
    const std::string key = (client != req.params.end()
                                 ? "client " + client->second
                                 : fmt::format("{}:{}", req.remote_addr, req.remote_port)) +
                            "/" + endpoint;
    const std::uint64_t generation = generations.Begin(key);
    const commands::Stop stop = [this, &key, generation] {
      return stopping.load() || !generations.Current(key, generation);
    };
    const Response response = Call(endpoint, parameters, options.limits, stop);
    generations.End(key, generation);
    SendJson(res, response.status, response.body);
  }

  void File(const httplib::Request& req, httplib::Response& res) {
    const std::string path = req.path == "/" ? "/index.html" : req.path;
    // Only the embedded files, by exact name: "/../x" or "/%2e%2e/x" names none of them.
    for (const Asset& asset : Assets()) {
      if (asset.path == path) {
        res.set_content(asset.data.data(), asset.data.size(), std::string(asset.mime).c_str());
        return;
      }
    }
    res.status = 404;
    res.set_content("not found: the explorer serves its embedded page only\n", "text/plain");
  }

  // A page of another origin may not drive the computations (the browser would send the
  // request; it only keeps the answer from that page), and a rebinding DNS name may not reach a
  // loopback server.
  httplib::Server::HandlerResponse Screen(const httplib::Request& req, httplib::Response& res) {
    // No compression: on a loopback connection it only costs time (httplib's brotli at its
    // highest quality takes seconds for a 1 MB simulation). The request object is httplib's own
    // non-const one, handed to this hook as const.
    const_cast<httplib::Request&>(req).headers.erase("Accept-Encoding");
    const std::string host = req.get_header_value("Host");
    if (IsLoopback(options.host) && !IsLoopback(HostName(host))) {
      res.status = 403;
      res.set_content("forbidden: this server answers to a loopback host name only\n",
                      "text/plain");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (req.has_header("Origin") && req.get_header_value("Origin") != "http://" + host) {
      res.status = 403;
      res.set_content("forbidden: requests from another origin are refused\n", "text/plain");
      return httplib::Server::HandlerResponse::Handled;
    }
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("Content-Security-Policy",
                   "default-src 'self'; img-src 'self' data: blob:; style-src 'self' "
                   "'unsafe-inline'; frame-ancestors 'none'");
    res.set_header("Cache-Control", "no-store");
    return httplib::Server::HandlerResponse::Unhandled;
  }
};

Server::Server(ServerOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  Impl& impl = *impl_;
  const int threads = impl.options.threads;
  impl.http.new_task_queue = [threads] {
    return new httplib::ThreadPool(static_cast<std::size_t>(threads));
  };
  // httplib's own cap, above ours, so that an oversized body gets our message rather than a
  // bare 413, while a huge one is not read at all.
  impl.http.set_payload_max_length(4 * impl.options.limits.max_body);
  // SO_REUSEADDR (a restart need not wait for TIME_WAIT) but not httplib's default SO_REUSEPORT,
  // under which a second server on the same port would bind and take half the requests.
  impl.http.set_socket_options([](int sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  impl.http.set_read_timeout(5, 0);
  impl.http.set_write_timeout(5, 0);
  impl.http.set_keep_alive_max_count(100);
  impl.http.set_pre_routing_handler(
      [&impl](const httplib::Request& req, httplib::Response& res) { return impl.Screen(req, res); });
  const auto api = [&impl](const httplib::Request& req, httplib::Response& res) {
    impl.Api(req, res);
  };
  impl.http.Get(R"(/api/([A-Za-z_]+))", api);
  impl.http.Post(R"(/api/([A-Za-z_]+))", api);
  impl.http.Get(R"(/.*)", [&impl](const httplib::Request& req, httplib::Response& res) {
    impl.File(req, res);
  });
  impl.http.set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
        std::string what = "unknown";
        try {
          std::rethrow_exception(ep);
        } catch (const std::exception& e) {
          what = e.what();
        } catch (...) {
        }
        SendJson(res, 500, {{"error", "failure: " + what}});
      });
}

Server::~Server() { Stop(); }

int Server::Bind() {
  Impl& impl = *impl_;
  if (impl.options.port < 0 || impl.options.port > 65535) {
    throw std::invalid_argument(fmt::format("port = {} is invalid: must be in [0, 65535]",
                                            impl.options.port));
  }
  if (impl.options.port == 0) {
    impl.port = impl.http.bind_to_any_port(impl.options.host);
  } else if (impl.http.bind_to_port(impl.options.host, impl.options.port)) {
    impl.port = impl.options.port;
  }
  if (impl.port <= 0) {
    throw std::invalid_argument(fmt::format(
        "port = {} is invalid: cannot listen on {}:{} (in use, or not an address of this "
        "machine)",
        impl.options.port, impl.options.host, impl.options.port));
  }
  return impl.port;
}

void Server::Serve() {
  impl_->serving = true;
  if (!impl_->stopping) impl_->http.listen_after_bind();
  impl_->serving = false;
}

void Server::Stop() {
  Impl& impl = *impl_;
  impl.stopping = true;
  // httplib's stop() does nothing until its loop runs: a Stop() right after Serve() began waits
  // for the loop (or for Serve() to see `stopping` and return), so that it cannot be lost.
  while (impl.serving && !impl.http.is_running()) std::this_thread::yield();
  impl.http.stop();
}

}  // namespace platoon::explorer
