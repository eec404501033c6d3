// The browser view's HTTP server against a real client (cpp-httplib's) and raw sockets, on a free
// 127.0.0.1 port: the state with its age, the event stream's order, the PNG's pixels, 404, a
// client that never reads, huge headers, loopback only.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <png.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <future>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include "net/http_server.hpp"

namespace tofnav::net {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

double unix_ms() {
  using namespace std::chrono;
  return duration<double, std::milli>(system_clock::now().time_since_epoch()).count();
}

std::unique_ptr<HttpServer> start_server(HttpServerOptions options = {}) {
  options.port = 0;
  auto server = HttpServer::start(options);
  EXPECT_TRUE(server.ok()) << server.error();
  return std::move(server).value();
}

json state(int index, double capture_unix_ms) {
  return json{{"index", index},
              {"t_ms", index * 33.3},
              {"capture_unix_ms", capture_unix_ms},
              {"phase", "navigation"},
              {"validity", "current"},
              {"angles", {{"radiographic_inclination_deg", 40.0 + index * 0.01}}}};
}

/// Waits (polling; the bound only guards against a hang) until `done` holds.
template <class F>
bool eventually(F done) {
  for (int i = 0; i < 3000; ++i) {
    if (done()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return done();
}

/// Reads /api/events on its own thread until `enough` says so; keeps every data event.
class EventReader {
 public:
  EventReader(int port, std::function<bool(const json&)> enough)
      : thread_([this, port, enough = std::move(enough)] { read(port, enough); }) {}
  std::vector<json> finish() {
    thread_.join();
    return events_;
  }

 private:
  void read(int port, const std::function<bool(const json&)>& enough) {
    httplib::Client client("127.0.0.1", port);
    client.set_read_timeout(60, 0);
    std::string buffer;
    bool done = false;
    client.Get("/api/events", [&](const char* data, std::size_t size) {
      buffer.append(data, size);
      for (auto end = buffer.find("\n\n"); end != std::string::npos; end = buffer.find("\n\n")) {
        std::istringstream block(buffer.substr(0, end));
        buffer.erase(0, end + 2);
        for (std::string line; std::getline(block, line);) {
          if (line.rfind("data: ", 0) != 0) continue;
          events_.push_back(json::parse(line.substr(6)));
          events_.back()["received_unix_ms"] = unix_ms();  // the test's clock, for the age
          done = done || enough(events_.back());
        }
      }
      return !done;
    });
  }
  std::vector<json> events_;
  std::thread thread_;
};

/// A raw TCP connection to 127.0.0.1:port (receive buffer as small as the kernel allows).
int connect_raw(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  const int small = 1024;
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  return fd;
}

TEST(HttpServer, StateIs503BeforeAnyStateThenThePublishedStateWithItsAge) {
  auto server = start_server();
  httplib::Client client("127.0.0.1", server->port());
  auto before = client.Get("/api/state");
  ASSERT_TRUE(before);
  EXPECT_EQ(before->status, 503);
  EXPECT_TRUE(json::parse(before->body).contains("error"));

  const double capture = unix_ms() - 250.0;
  server->publish_state(state(7, capture));
  const double asked = unix_ms();
  auto after = client.Get("/api/state");
  const double answered = unix_ms();
  ASSERT_TRUE(after);
  EXPECT_EQ(after->status, 200);
  EXPECT_EQ(after->get_header_value("Content-Type"), "application/json");
  const json got = json::parse(after->body);
  json expected = state(7, capture);
  const double age = got.at("age_ms").get<double>();
  // The age is the server's clock at sending minus the capture time: between the two readings
  // of the same clock around the request.
  EXPECT_GE(age, asked - capture - 1.0);
  EXPECT_LE(age, answered - capture + 1.0);
  json without_age = got;
  without_age.erase("age_ms");
  EXPECT_EQ(without_age, expected);
}

TEST(HttpServer, APublishedAgeIsReplacedByTheAgeAtSending) {
  auto server = start_server();
  json s = state(1, unix_ms() - 1000.0);
  s["age_ms"] = -5.0;
  server->publish_state(s);
  httplib::Client client("127.0.0.1", server->port());
  auto res = client.Get("/api/state");
  ASSERT_TRUE(res);
  EXPECT_GE(json::parse(res->body).at("age_ms").get<double>(), 999.0);
  EXPECT_EQ(res->body.find("age_ms"), res->body.rfind("age_ms"));  // once
}

TEST(HttpServer, PublishRejectsAStateWithoutCaptureTime) {
  auto server = start_server();
  EXPECT_THROW(server->publish_state(json{{"index", 1}}), std::invalid_argument);
  EXPECT_THROW(server->publish_state(json{{"capture_unix_ms", "soon"}}), std::invalid_argument);
  EXPECT_THROW(server->publish_state(json::array({1, 2})), std::invalid_argument);
  EXPECT_THROW(server->publish_image(1, 4, 4, std::vector<std::uint8_t>(15)),
               std::invalid_argument);
}

TEST(HttpServer, EventsDeliverStatesInPublicationOrderNeverAnOlderAfterANewer) {
  auto server = start_server();
  constexpr int kStates = 300;
  EventReader reader(server->port(),
                     [](const json& e) { return e.at("index").get<int>() == kStates - 1; });
  ASSERT_TRUE(eventually([&] { return server->event_streams() == 1; }));
  const double capture = unix_ms();
  for (int i = 0; i < kStates; ++i) {
    server->publish_state(state(i, capture));
    if (i % 10 == 0) std::this_thread::sleep_for(1ms);  // some states are seen one by one
  }
  const std::vector<json> events = reader.finish();
  ASSERT_FALSE(events.empty());
  for (std::size_t k = 1; k < events.size(); ++k) {
    EXPECT_LT(events[k - 1].at("index").get<int>(), events[k].at("index").get<int>()) << k;
  }
  EXPECT_EQ(events.back().at("index").get<int>(), kStates - 1);
  for (const json& e : events) {  // the age at sending: after the capture, before the reception
    EXPECT_GE(e.at("age_ms").get<double>(), 0.0);
    EXPECT_LE(e.at("age_ms").get<double>(), e.at("received_unix_ms").get<double>() - capture + 1.0);
  }
  json last = events.back();
  last.erase("age_ms");
  last.erase("received_unix_ms");
  EXPECT_EQ(last, state(kStates - 1, capture));
  EXPECT_TRUE(eventually([&] { return server->event_streams() == 0; }));  // reader hung up
}

TEST(HttpServer, ANewStreamGetsTheLatestStateAtOnce) {
  auto server = start_server();
  server->publish_state(state(41, unix_ms()));
  server->publish_state(state(42, unix_ms()));
  EventReader reader(server->port(), [](const json&) { return true; });
  const std::vector<json> events = reader.finish();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].at("index"), 42);
}

/// Decodes PNG bytes with libpng's reader into 8-bit grey.
std::vector<std::uint8_t> decode_grey(const std::string& png, int& width, int& height) {
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&image, png.data(), png.size())) return {};
  image.format = PNG_FORMAT_GRAY;
  std::vector<std::uint8_t> pixels(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, pixels.data(), 0, nullptr)) return {};
  width = static_cast<int>(image.width);
  height = static_cast<int>(image.height);
  return pixels;
}

std::uint32_t big_endian(const std::string& bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t k = 0; k < 4; ++k) v = (v << 8) | static_cast<std::uint8_t>(bytes[at + k]);
  return v;
}

TEST(HttpServer, ImageIsThePublishedPixelsAsPng) {
  auto server = start_server();
  httplib::Client client("127.0.0.1", server->port());
  auto none = client.Get("/api/image.png");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 503);

  const int width = 37, height = 23;
  std::vector<std::uint8_t> grey(width * height);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) grey[v * width + u] = static_cast<std::uint8_t>(u * 7 + v * 11);
  }
  server->publish_image(118, width, height, grey);
  auto res = client.Get("/api/image.png");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(res->get_header_value("Content-Type"), "image/png");
  EXPECT_EQ(res->get_header_value("X-Frame-Index"), "118");
  ASSERT_GT(res->body.size(), 24u);
  EXPECT_EQ(res->body.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(res->body.substr(12, 4), "IHDR");
  EXPECT_EQ(big_endian(res->body, 16), 37u);
  EXPECT_EQ(big_endian(res->body, 20), 23u);
  int w = 0, h = 0;
  EXPECT_EQ(decode_grey(res->body, w, h), grey);
  EXPECT_EQ(w, width);
  EXPECT_EQ(h, height);

  std::vector<std::uint8_t> newer(width * height, 200);
  server->publish_image(119, width, height, newer);
  auto next = client.Get("/api/image.png");
  ASSERT_TRUE(next);
  EXPECT_EQ(next->get_header_value("X-Frame-Index"), "119");
  EXPECT_EQ(decode_grey(next->body, w, h), newer);
}

TEST(HttpServer, UnknownPathsAre404) {
  auto server = start_server();
  server->publish_state(state(1, unix_ms()));
  httplib::Client client("127.0.0.1", server->port());
  for (const char* path : {"/nope", "/api", "/api/state/x", "/api/image.jpg", "/index.html"}) {
    auto res = client.Get(path);
    ASSERT_TRUE(res) << path;
    EXPECT_EQ(res->status, 404) << path;
  }
  auto post = client.Post("/api/state", "{}", "application/json");
  ASSERT_TRUE(post);
  EXPECT_NE(post->status, 200);
}

TEST(HttpServer, ThePageIsOneSelfContainedDocument) {
  auto server = start_server();
  httplib::Client client("127.0.0.1", server->port());
  auto res = client.Get("/");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(res->get_header_value("Content-Type"), "text/html; charset=utf-8");
  const std::string& page = res->body;
  for (const char* id : {"id=\"ri\"", "id=\"ra\"", "id=\"validity\"", "id=\"phase\"",
                         "id=\"next-step\"", "id=\"age\"", "id=\"image\""}) {
    EXPECT_NE(page.find(id), std::string::npos) << id;
  }
  EXPECT_NE(page.find("<style>"), std::string::npos);
  EXPECT_NE(page.find("new EventSource"), std::string::npos);  // the script is inlined
  EXPECT_EQ(page.find("@VIEW_"), std::string::npos);           // no marker left
  // Offline: nothing is fetched from another host.
  EXPECT_EQ(page.find("http://"), std::string::npos);
  EXPECT_EQ(page.find("https://"), std::string::npos);
  EXPECT_EQ(page.find("src=\"//"), std::string::npos);
}

TEST(HttpServer, AClientThatNeverReadsDoesNotBlockPublishingNorTheOtherStreams) {
  HttpServerOptions options;
  options.write_timeout_ms = 300;
  auto server = start_server(options);
  const int stuck = connect_raw(server->port());
  const std::string request = "GET /api/events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  ASSERT_EQ(::send(stuck, request.data(), request.size(), 0), static_cast<ssize_t>(request.size()));
  constexpr int kStates = 5000;
  EventReader reader(server->port(),
                     [](const json& e) { return e.at("index").get<int>() == kStates - 1; });
  ASSERT_TRUE(eventually([&] { return server->event_streams() == 2; }));

  // 5000 states of ~2 KB (10 MB, far more than the socket buffers hold): publishing only stores
  // and notifies, so it finishes while the stuck stream's worker waits on its full socket.
  const std::string padding(2000, 'x');
  auto publishing = std::async(std::launch::async, [&] {
    for (int i = 0; i < kStates; ++i) {
      json s = state(i, unix_ms());
      s["padding"] = padding;
      server->publish_state(s);
    }
  });
  ASSERT_EQ(publishing.wait_for(60s), std::future_status::ready) << "publish_state blocked";
  const std::vector<json> events = reader.finish();  // the reading stream got the last state
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back().at("index").get<int>(), kStates - 1);
  // The stuck stream is closed by the write timeout while its client is still connected. Its
  // worker sends only the newest state, so on a loaded machine it may have skipped enough of
  // the 10 MB not to fill the socket buffers yet: publishing goes on until they are full.
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  for (int i = kStates; server->event_streams() > 0 && std::chrono::steady_clock::now() < deadline;
       ++i) {
    json s = state(i, unix_ms());
    s["padding"] = padding;
    server->publish_state(s);
    std::this_thread::sleep_for(1ms);
  }
  EXPECT_EQ(server->event_streams(), 0);
  ::close(stuck);
}

TEST(HttpServer, AHugeHeaderIsRefusedAndTheServerGoesOn) {
  auto server = start_server();
  server->publish_state(state(3, unix_ms()));
  const int fd = connect_raw(server->port());
  std::string request = "GET /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Big: ";
  request += std::string(200000, 'a') + "\r\n\r\n";
  ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);  // may fail once the server hangs up
  char reply[256] = {};
  const ssize_t n = ::recv(fd, reply, sizeof reply - 1, 0);
  ::close(fd);
  if (n > 0) {
    EXPECT_EQ(std::string(reply).find("HTTP/1.1 200"), std::string::npos) << reply;
  }
  httplib::Client client("127.0.0.1", server->port());
  auto res = client.Get("/api/state");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
}

TEST(HttpServer, APathThatIsNotUtf8Is404WithItsJsonAndTheServerGoesOn) {
  // Found by fuzz_http: the 404 body names the path, whose byte 0x81 made the JSON writer throw
  // on the server's thread, which ended the process (std::terminate).
  auto server = start_server();
  server->publish_state(state(3, unix_ms()));
  for (const char* path : {"/\x81", "/%81%FF", "/caf\xc3"}) {
    const int fd = connect_raw(server->port());
    const std::string request =
        std::string("GET ") + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
    ASSERT_EQ(::send(fd, request.data(), request.size(), MSG_NOSIGNAL),
              static_cast<ssize_t>(request.size()));
    std::string reply;
    char buf[1024];
    for (ssize_t n; (n = ::recv(fd, buf, sizeof buf, 0)) > 0;) reply.append(buf, n);
    ::close(fd);
    EXPECT_EQ(reply.rfind("HTTP/1.1 404", 0), 0u) << path << ": " << reply;
    const json body = json::parse(reply.substr(reply.find("\r\n\r\n") + 4), nullptr, false);
    ASSERT_TRUE(body.is_object()) << path << ": " << reply;
    EXPECT_NE(body.value("error", std::string()).find("not found: /"), std::string::npos);
  }
  httplib::Client client("127.0.0.1", server->port());
  auto res = client.Get("/api/state");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
}

/// The local addresses of the sockets listening on `port` (from /proc/net/tcp, hex as the
/// kernel writes them: 0100007F is 127.0.0.1).
std::vector<std::string> listening_addresses(int port) {
  std::ifstream tcp("/proc/net/tcp");
  std::vector<std::string> found;
  std::string line;
  std::getline(tcp, line);  // header
  char want_port[8];
  std::snprintf(want_port, sizeof want_port, "%04X", port);
  while (std::getline(tcp, line)) {
    std::istringstream fields(line);
    std::string slot, local, remote, st;
    fields >> slot >> local >> remote >> st;
    if (st == "0A" && local.substr(local.find(':') + 1) == want_port) {
      found.push_back(local.substr(0, local.find(':')));
    }
  }
  return found;
}

TEST(HttpServer, ListensOnLoopbackOnly) {
  auto server = start_server();
  EXPECT_EQ(server->url(), "http://127.0.0.1:" + std::to_string(server->port()) + "/");
  EXPECT_EQ(listening_addresses(server->port()), std::vector<std::string>{"0100007F"});
}

TEST(HttpServer, ASecondServerOnTheSamePortFailsNamingAddressAndPort) {
  auto first = start_server();
  HttpServerOptions options;
  options.port = first->port();
  auto second = HttpServer::start(options);
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.error().find("127.0.0.1:" + std::to_string(first->port())), std::string::npos)
      << second.error();
  options.port = 70000;
  EXPECT_FALSE(HttpServer::start(options).ok());
}

TEST(HttpServer, StreamsBeyondTheLimitGet503AndTheOtherRequestsStillWork) {
  HttpServerOptions options;
  options.threads = 4;
  options.max_event_streams = 2;
  auto server = start_server(options);
  EventReader first(server->port(), [](const json& e) { return e.at("index") == 9; });
  EventReader second(server->port(), [](const json& e) { return e.at("index") == 9; });
  ASSERT_TRUE(eventually([&] { return server->event_streams() == 2; }));
  httplib::Client client("127.0.0.1", server->port());
  auto third = client.Get("/api/events");
  ASSERT_TRUE(third);
  EXPECT_EQ(third->status, 503);
  EXPECT_EQ(server->event_streams(), 2);
  server->publish_state(state(9, unix_ms()));
  auto res = client.Get("/api/state");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(first.finish().back().at("index"), 9);
  EXPECT_EQ(second.finish().back().at("index"), 9);
  options.max_event_streams = 4;
  EXPECT_FALSE(HttpServer::start(options).ok());  // no worker left for anything else
}

TEST(HttpServer, StoppingClosesOpenStreams) {
  auto server = start_server();
  EventReader reader(server->port(), [](const json&) { return false; });  // reads forever
  ASSERT_TRUE(eventually([&] { return server->event_streams() == 1; }));
  server->publish_state(state(1, unix_ms()));
  server.reset();                                    // returns only after the stream has ended
  const std::vector<json> events = reader.finish();  // and the client saw the end
  EXPECT_LE(events.size(), 1u);
}

}  // namespace
}  // namespace tofnav::net
