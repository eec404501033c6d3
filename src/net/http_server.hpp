#pragma once
// The HTTP server of the browser view of `tofnav serve`: one embedded page (GET /), the latest
// state as JSON (GET /api/state), the same as server-sent events (GET /api/events) and the latest
// image as PNG (GET /api/image.png). Publishing never blocks on a client: it stores the newest
// state and wakes the streams; each stream's worker sends the newest state when its socket can
// take it (a slow stream skips states, never queues them; a stuck one is closed by the write
// timeout).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/result.hpp"

namespace tofnav::net {

struct HttpServerOptions {
  std::string listen = "127.0.0.1";  ///< address to bind
  int port = 8080;                   ///< 0 = a free port
  int threads = 32;                  ///< worker threads (each open event stream holds one)
  double keepalive_ms = 1000;  ///< an event stream with nothing new gets a comment line this often
  double read_timeout_ms = 5000;    ///< a client silent this long mid-request is dropped
  double write_timeout_ms = 2000;   ///< a client that takes nothing for this long is disconnected
  double idle_keepalive_ms = 2000;  ///< idle keep-alive connections close (whole s, >= 1)
  std::size_t max_body_bytes = 65536;     ///< larger request bodies are refused (413)
  std::size_t send_buffer_bytes = 65536;  ///< per-connection socket buffer (bounds a stuck client)
  int max_event_streams = 24;  ///< more /api/events get 503; below threads, to keep some workers
};

class HttpServer {
 public:
  /// Binds options.listen:options.port and starts serving; the error names the address and port.
  static Result<std::unique_ptr<HttpServer>> start(const HttpServerOptions& options);
  ~HttpServer();  ///< stops, closes every stream (a stuck one within write_timeout_ms)
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  int port() const;
  std::string url() const;  ///< "http://127.0.0.1:PORT/"
  /// The latest state (a JSON object). It must hold "capture_unix_ms" (the frame's capture time,
  /// ms since the Unix epoch): /api/state and every event add "age_ms" = now - capture_unix_ms at
  /// sending. Pushed to every open /api/events stream (newest wins: a slow stream skips states,
  /// never queues them). Throws std::invalid_argument on a non-object or a missing capture time.
  void publish_state(const nlohmann::json& state);
  /// The latest 8-bit grey image (row-major, width*height bytes), served as PNG at /api/image.png
  /// (encoded lazily on request, cached per index; header X-Frame-Index). Throws
  /// std::invalid_argument when the size does not match.
  void publish_image(int index, int width, int height, std::vector<std::uint8_t> grey);
  int event_streams() const;  ///< open /api/events connections

  struct Impl;

 private:
  explicit HttpServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace tofnav::net
