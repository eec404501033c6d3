// serve_load --igtl HOST:PORT [--http URL] [--igtl-clients N] [--event-streams M]
// Connects N OpenIGTLink clients (the real library's ClientSocket) and M /api/events streams
// to a running `tofnav serve`, reads until the server closes, and prints one JSON line: per
// kind the messages / events received (min, max over the clients) and the CupAngles frames.
#include <igtlClientSocket.h>
#include <igtlMessageHeader.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <httplib.h>
#include <nlohmann/json.hpp>

namespace {

struct Counts {
  long messages = 0, cup_angles = 0, transforms = 0;
};

Counts igtl_client(const std::string& host, int port) {
  Counts c;
  igtl::ClientSocket::Pointer s = igtl::ClientSocket::New();
  if (s->ConnectToServer(host.c_str(), port) != 0) return c;
  for (;;) {
    igtl::MessageHeader::Pointer h = igtl::MessageHeader::New();
    h->InitPack();
    if (s->Receive(h->GetPackPointer(), h->GetPackSize()) != h->GetPackSize()) break;
    if (h->Unpack() == 0) break;
    ++c.messages;
    if (std::strcmp(h->GetDeviceName(), "CupAngles") == 0) ++c.cup_angles;
    if (std::strcmp(h->GetDeviceType(), "TRANSFORM") == 0) ++c.transforms;
    if (s->Skip(h->GetBodySizeToRead(), 1) == 0 && h->GetBodySizeToRead() > 0) break;
  }
  return c;
}

long event_stream(const std::string& url) {
  const auto scheme_end = url.find("://");
  const auto path_start = url.find('/', scheme_end + 3);
  httplib::Client client(url.substr(0, path_start));
  client.set_read_timeout(5, 0);
  long events = 0;
  std::string buffer;
  client.Get("/api/events", [&](const char* data, size_t n) {
    buffer.append(data, n);
    for (std::size_t p; (p = buffer.find("\n\n")) != std::string::npos;) {
      if (buffer.rfind("data:", 0) == 0) ++events;
      buffer.erase(0, p + 2);
    }
    return true;
  });
  return events;
}

}  // namespace

int main(int argc, char** argv) {
  std::string igtl, http;
  int clients = 20, streams = 5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has = i + 1 < argc;
    if (a == "--igtl" && has)
      igtl = argv[++i];
    else if (a == "--http" && has)
      http = argv[++i];
    else if (a == "--igtl-clients" && has)
      clients = std::atoi(argv[++i]);
    else if (a == "--event-streams" && has)
      streams = std::atoi(argv[++i]);
    else {
      std::fprintf(stderr,
                   "usage: serve_load --igtl HOST:PORT [--http URL] [--igtl-clients N] "
                   "[--event-streams M]\n");
      return a == "--help" ? 0 : 2;
    }
  }
  const auto colon = igtl.rfind(':');
  if (colon == std::string::npos) {
    std::fprintf(stderr, "serve_load: --igtl HOST:PORT is required\n");
    return 2;
  }
  const std::string host = igtl.substr(0, colon);
  const int port = std::atoi(igtl.c_str() + colon + 1);
  std::vector<Counts> counts(static_cast<std::size_t>(clients));
  std::vector<long> events(static_cast<std::size_t>(http.empty() ? 0 : streams));
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    threads.emplace_back([&, i] { counts[i] = igtl_client(host, port); });
  }
  for (std::size_t i = 0; i < events.size(); ++i) {
    threads.emplace_back([&, i] { events[i] = event_stream(http); });
  }
  for (std::thread& t : threads) t.join();
  const auto minmax = [](const std::vector<long>& v) {
    if (v.empty()) return nlohmann::json::array({0, 0});
    return nlohmann::json::array(
        {*std::min_element(v.begin(), v.end()), *std::max_element(v.begin(), v.end())});
  };
  std::vector<long> cup, messages;
  for (const Counts& c : counts) {
    cup.push_back(c.cup_angles);
    messages.push_back(c.messages);
  }
  nlohmann::json out = {{"igtl_clients", clients},
                        {"cup_angles_min_max", minmax(cup)},
                        {"messages_min_max", minmax(messages)},
                        {"event_streams", events.size()},
                        {"events_min_max", minmax(events)}};
  std::printf("%s\n", out.dump().c_str());
  return 0;
}
