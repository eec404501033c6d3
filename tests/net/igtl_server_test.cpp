// IgtlServer against the real library's igtl::ClientSocket: what a client receives (decoded by
// libopenigtlink), many clients, a client that never reads, clients that send garbage, binding.

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <igtlClientSocket.h>
#include <igtlMessageHeader.h>
#include <igtlStatusMessage.h>
#include <igtlStringMessage.h>
#include <igtlTransformMessage.h>
#include <igtl_util.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>
#include <thread>

#include "net/igtl_server.hpp"

namespace tofnav::net {
namespace {

using Bytes = std::vector<std::uint8_t>;
using std::chrono::milliseconds;

std::uint64_t be_read(const std::uint8_t* p, int width) {
  std::uint64_t v = 0;
  for (int i = 0; i < width; ++i) v = (v << 8) | p[i];
  return v;
}

void be_write(std::uint8_t* p, std::uint64_t v, int width) {
  for (int i = 0; i < width; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * (width - 1 - i)));
}

std::uint64_t body_crc(const std::uint8_t* body, std::size_t size) {
  return crc64(const_cast<std::uint8_t*>(body), size, crc64(nullptr, 0, 0));
}

/// One received message, decoded by libopenigtlink (CRC checked by its Unpack(1)).
struct Received {
  int header_version = 0;
  std::string type;
  std::string name;
  double timestamp_s = 0;
  igtl::MessageBase::Pointer message;  ///< a TransformMessage, StringMessage or StatusMessage
};

/// A version-2 message's content as a version-1 message the 1.11 library reads: the extended
/// header and metadata (sizes from the extended header) cut off, body size and CRC set anew.
Bytes as_version_1(const Bytes& header, const Bytes& body) {
  EXPECT_EQ(be_read(header.data() + 50, 8), body_crc(body.data(), body.size())) << "v2 body CRC";
  const std::size_t ext = be_read(body.data(), 2);
  const std::size_t meta = be_read(body.data() + 2, 2) + be_read(body.data() + 4, 4);
  Bytes out(header);
  out.insert(out.end(), body.begin() + ext, body.end() - meta);
  be_write(out.data(), 1, 2);
  be_write(out.data() + 42, out.size() - 58, 8);
  be_write(out.data() + 50, body_crc(out.data() + 58, out.size() - 58), 8);
  return out;
}

igtl::MessageBase::Pointer new_message_of_type(const std::string& type) {
  if (type == "TRANSFORM") return igtl::TransformMessage::New().GetPointer();
  if (type == "STRING") return igtl::StringMessage::New().GetPointer();
  if (type == "STATUS") return igtl::StatusMessage::New().GetPointer();
  return nullptr;
}

class TestClient {
 public:
  explicit TestClient(int port) : socket_(igtl::ClientSocket::New()) {
    connected_ = socket_->ConnectToServer("127.0.0.1", port) == 0;
    socket_->SetReceiveTimeout(10000);  // a failing test ends instead of hanging
  }
  bool connected() const { return connected_; }
  igtl::ClientSocket* socket() { return socket_.GetPointer(); }

  bool send(const Bytes& bytes) {
    return socket_->Send(bytes.data(), static_cast<int>(bytes.size())) == 1;
  }

  /// The next message, or nullopt when the connection closed (or 10 s passed).
  std::optional<Received> receive() {
    Bytes header(58);
    if (!receive_exact(header.data(), header.size())) return std::nullopt;
    Bytes body(be_read(header.data() + 42, 8));
    if (!receive_exact(body.data(), body.size())) return std::nullopt;
    Received got;
    got.header_version = static_cast<int>(be_read(header.data(), 2));
    Bytes v1(header);
    if (got.header_version == 2) {
      v1 = as_version_1(header, body);
    } else {
      v1.insert(v1.end(), body.begin(), body.end());
    }
    return decode(v1, got);
  }

  /// True when the server closed the connection (recv() returned 0 within 10 s).
  bool closed_by_server() {
    std::uint8_t byte = 0;
    while (true) {
      const int n = socket_->Receive(&byte, 1);
      if (n <= 0) return true;
      if (n < 0) return false;
    }
  }

 private:
  bool receive_exact(std::uint8_t* data, std::size_t size) {
    return size == 0 || socket_->Receive(data, static_cast<int>(size)) == static_cast<int>(size);
  }

  static std::optional<Received> decode(const Bytes& v1, Received got) {
    igtl::MessageHeader::Pointer header = igtl::MessageHeader::New();
    header->InitPack();
    std::memcpy(header->GetPackPointer(), v1.data(), header->GetPackSize());
    header->Unpack();
    got.type = header->GetDeviceType();
    got.name = header->GetDeviceName();
    got.message = new_message_of_type(got.type);
    if (!got.message) {
      ADD_FAILURE() << "unexpected message type " << got.type;
      return std::nullopt;
    }
    got.message->SetMessageHeader(header);
    got.message->AllocatePack();
    std::memcpy(got.message->GetPackBodyPointer(), v1.data() + 58, v1.size() - 58);
    if (!(got.message->Unpack(1) & igtl::MessageHeader::UNPACK_BODY)) {
      ADD_FAILURE() << got.type << " " << got.name << ": body or CRC rejected by the library";
      return std::nullopt;
    }
    igtl::TimeStamp::Pointer stamp = igtl::TimeStamp::New();
    got.message->GetTimeStamp(stamp);
    got.timestamp_s = stamp->GetTimeStamp();
    return got;
  }

  igtl::ClientSocket::Pointer socket_;
  bool connected_ = false;
};

std::string text_of(const Received& got) {
  return static_cast<igtl::StringMessage*>(got.message.GetPointer())->GetString();
}

std::unique_ptr<IgtlServer> start_server(IgtlServerOptions options = {}) {
  options.port = 0;
  auto server = IgtlServer::start(options);
  if (!server) ADD_FAILURE() << server.error();
  return server ? std::move(*server) : nullptr;
}

/// Waits (at most 10 s) until `done()` holds; true when it did.
template <class Predicate>
bool eventually(Predicate done) {
  for (int i = 0; i < 1000; ++i) {
    if (done()) return true;
    std::this_thread::sleep_for(milliseconds(10));
  }
  return done();
}

bool wait_clients(IgtlServer& server, int n) {
  return eventually([&] { return server.client_count() >= n; });
}

Eigen::Isometry3d pose_of(double angle, const Eigen::Vector3d& t) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d(0.2, -1, 0.5).normalized()).matrix();
  pose.translation() = t;
  return pose;
}

IgtlFrame string_frame(int index, std::size_t padding = 0) {
  IgtlFrame frame;
  frame.timestamp_s = 1766548800.0 + index / 30.0;
  frame.strings = {{"CupAngles", "{\"index\": " + std::to_string(index) + ", \"pad\": \"" +
                                     std::string(padding, 'p') + "\"}"}};
  return frame;
}

int index_of(const Received& got) {
  const std::string text = text_of(got);
  return std::stoi(text.substr(text.find(':') + 1));
}

class IgtlServerVersions : public ::testing::TestWithParam<int> {};

TEST_P(IgtlServerVersions, AClientReceivesTheTransformsExactMatrixNameAndTimestamp) {
  IgtlServerOptions options;
  options.header_version = GetParam();
  auto server = start_server(options);
  ASSERT_TRUE(server);
  TestClient client(server->port());
  ASSERT_TRUE(client.connected());
  ASSERT_TRUE(wait_clients(*server, 1));
  IgtlFrame frame;
  frame.timestamp_s = 1766548800.123456;
  frame.transforms = {{"ImpactorToReference", pose_of(0.9, {-12.25, 401.5, 987.125})}};
  server->publish(frame);
  auto got = client.receive();
  ASSERT_TRUE(got);
  EXPECT_EQ(got->header_version, GetParam());
  EXPECT_EQ(got->type, "TRANSFORM");
  EXPECT_EQ(got->name, "ImpactorToReference");
  EXPECT_NEAR(got->timestamp_s, frame.timestamp_s, 1e-6);
  igtl::Matrix4x4 m;
  static_cast<igtl::TransformMessage*>(got->message.GetPointer())->GetMatrix(m);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      EXPECT_EQ(m[r][c], static_cast<float>(frame.transforms[0].pose.matrix()(r, c)));
    }
  }
}

TEST_P(IgtlServerVersions, StringTextRoundTripsIncludingA2KbJson) {
  IgtlServerOptions options;
  options.header_version = GetParam();
  auto server = start_server(options);
  ASSERT_TRUE(server);
  TestClient client(server->port());
  ASSERT_TRUE(wait_clients(*server, 1));
  std::string json =
      "{\"phase\": \"navigation\", \"next\": \"tilt the cup 3\xc2\xb0\", \"pad\": \"";
  json += std::string(2048, 'x') + "\"}";
  IgtlFrame frame;
  frame.strings = {{"CupAngles", json}, {"Short", "ok"}};
  server->publish(frame);
  auto first = client.receive();
  auto second = client.receive();
  ASSERT_TRUE(first && second);
  EXPECT_EQ(first->name, "CupAngles");
  EXPECT_EQ(text_of(*first), json);
  EXPECT_EQ(static_cast<igtl::StringMessage*>(first->message.GetPointer())->GetEncoding(), 106);
  EXPECT_EQ(second->name, "Short");
  EXPECT_EQ(text_of(*second), "ok");
}

INSTANTIATE_TEST_SUITE_P(HeaderVersion, IgtlServerVersions, ::testing::Values(1, 2));

TEST(IgtlServer, EveryMessageOfAFrameCarriesTheFramesTimestamp) {
  auto server = start_server();
  ASSERT_TRUE(server);
  TestClient client(server->port());
  ASSERT_TRUE(wait_clients(*server, 1));
  for (int f = 0; f < 3; ++f) {
    IgtlFrame frame;
    frame.timestamp_s = 1766548800.5 + 7.25 * f;
    frame.transforms = {{"ImpactorToReference", pose_of(0.1 * f, {1, 2, 3})},
                        {"ReferenceToTracker", pose_of(0.2, {4, 5, 6.0 + f})}};
    frame.strings = {{"CupAngles", "{}"}};
    server->publish(frame);
    for (const char* name : {"ImpactorToReference", "ReferenceToTracker", "CupAngles"}) {
      auto got = client.receive();
      ASSERT_TRUE(got);
      EXPECT_EQ(got->name, name);
      EXPECT_NEAR(got->timestamp_s, frame.timestamp_s, 1e-6) << name << " of frame " << f;
    }
  }
}

TEST(IgtlServer, GetStatusIsAnsweredWithAStatusInTheRequestsHeaderVersion) {
  IgtlServerOptions options;
  options.device_name = "tofnav";
  auto server = start_server(options);
  ASSERT_TRUE(server);
  server->set_status(igtl::StatusMessage::STATUS_NOT_READY, "waiting for the DRF");
  TestClient client(server->port());
  ASSERT_TRUE(client.connected());
  igtl::GetStatusMessage::Pointer request = igtl::GetStatusMessage::New();
  request->SetDeviceName("Slicer");
  request->Pack();
  ASSERT_EQ(client.socket()->Send(request->GetPackPointer(), request->GetPackSize()), 1);
  auto got = client.receive();
  ASSERT_TRUE(got);
  EXPECT_EQ(got->header_version, 1);  // the library's request is version 1, so is the answer
  EXPECT_EQ(got->type, "STATUS");
  EXPECT_EQ(got->name, "tofnav");
  auto* status = static_cast<igtl::StatusMessage*>(got->message.GetPointer());
  EXPECT_EQ(status->GetCode(), igtl::StatusMessage::STATUS_NOT_READY);
  EXPECT_STREQ(status->GetStatusString(), "waiting for the DRF");
  EXPECT_EQ(server->stats().status_answered, 1);
}

TEST(IgtlServer, AVersion2GetStatusIsAnsweredInVersion2) {
  auto server = start_server();
  ASSERT_TRUE(server);
  TestClient client(server->port());
  igtl::GetStatusMessage::Pointer request = igtl::GetStatusMessage::New();
  request->Pack();
  const auto* p = static_cast<const std::uint8_t*>(request->GetPackPointer());
  // Protocol 3's empty-bodied GET_STATUS: header version 2, body = extended header + index count.
  Bytes v2(p, p + request->GetPackSize());
  const Bytes body = {0, 12, 0, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  v2.insert(v2.end(), body.begin(), body.end());
  be_write(v2.data(), 2, 2);
  be_write(v2.data() + 42, body.size(), 8);
  be_write(v2.data() + 50, body_crc(body.data(), body.size()), 8);
  ASSERT_TRUE(client.send(v2));
  auto got = client.receive();
  ASSERT_TRUE(got);
  EXPECT_EQ(got->type, "STATUS");
  EXPECT_EQ(got->header_version, 2);
  EXPECT_EQ(static_cast<igtl::StatusMessage*>(got->message.GetPointer())->GetCode(),
            igtl::StatusMessage::STATUS_OK);
}

TEST(IgtlServer, UnknownAndOtherValidIncomingMessagesAreReadPastAndIgnored) {
  auto server = start_server();
  ASSERT_TRUE(server);
  TestClient client(server->port());
  Bytes unknown(58, 0);
  unknown[1] = 1;
  std::memcpy(unknown.data() + 2, "TOFNAV_XYZ", 10);
  const Bytes body(5000, 0x5a);
  be_write(unknown.data() + 42, body.size(), 8);
  be_write(unknown.data() + 50, body_crc(body.data(), body.size()), 8);
  unknown.insert(unknown.end(), body.begin(), body.end());
  ASSERT_TRUE(client.send(unknown));
  igtl::TransformMessage::Pointer transform = igtl::TransformMessage::New();
  transform->SetDeviceName("FromSlicer");
  transform->Pack();
  ASSERT_EQ(client.socket()->Send(transform->GetPackPointer(), transform->GetPackSize()), 1);
  igtl::GetStatusMessage::Pointer request = igtl::GetStatusMessage::New();
  request->Pack();
  ASSERT_EQ(client.socket()->Send(request->GetPackPointer(), request->GetPackSize()), 1);
  auto got = client.receive();  // the first answer is the STATUS: the rest was ignored
  ASSERT_TRUE(got);
  EXPECT_EQ(got->type, "STATUS");
  EXPECT_EQ(server->stats().clients_dropped_bad, 0);
  EXPECT_EQ(server->client_count(), 1);
}

TEST(IgtlServer, TwentyClientsAllReceiveEveryFrameInOrder) {
  constexpr int kClients = 20;
  constexpr int kFrames = 300;
  auto server = start_server();
  ASSERT_TRUE(server);
  std::vector<std::unique_ptr<TestClient>> clients;
  for (int i = 0; i < kClients; ++i) {
    clients.push_back(std::make_unique<TestClient>(server->port()));
    ASSERT_TRUE(clients.back()->connected()) << "client " << i;
  }
  std::atomic<bool> stop{false};
  ASSERT_TRUE(server->wait_for_clients(kClients, stop));
  std::vector<int> in_order(kClients, 0);
  std::vector<std::thread> readers;
  for (int i = 0; i < kClients; ++i) {
    readers.emplace_back([&, i] {
      for (int f = 0; f < kFrames; ++f) {
        auto got = clients[i]->receive();
        if (!got || index_of(*got) != f) return;
        ++in_order[i];
      }
    });
  }
  for (int f = 0; f < kFrames; ++f) server->publish(string_frame(f, 200));
  for (auto& reader : readers) reader.join();
  for (int i = 0; i < kClients; ++i) EXPECT_EQ(in_order[i], kFrames) << "client " << i;
  const IgtlServerStats stats = server->stats();
  EXPECT_EQ(stats.clients, kClients);
  EXPECT_EQ(stats.frames_published, kFrames);
  EXPECT_EQ(stats.messages_sent, kClients * kFrames);
  EXPECT_EQ(stats.messages_dropped, 0);
}

TEST(IgtlServer, AClientThatNeverReadsStallsNeitherPublishNorTheOthers) {
  constexpr int kFrames = 2000;
  IgtlServerOptions options;
  options.max_queue_bytes = 256 * 1024;  // 2000 frames of ~1.1 KB overflow it
  options.max_backlog_s = 2.0;
  auto server = start_server(options);
  ASSERT_TRUE(server);
  TestClient slow(server->port());  // connects, never reads
  TestClient fast(server->port());
  ASSERT_TRUE(slow.connected() && fast.connected());
  ASSERT_TRUE(wait_clients(*server, 2));
  std::atomic<int> received{0};
  std::atomic<bool> in_order{true};
  std::thread reader([&] {
    for (int f = 0; f < kFrames; ++f) {
      auto got = fast.receive();
      if (!got || index_of(*got) != f) {
        in_order = false;
        return;
      }
      ++received;
    }
  });
  double slowest_publish_s = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int f = 0; f < kFrames; ++f) {
    const auto before = std::chrono::steady_clock::now();
    server->publish(string_frame(f, 1000));
    const std::chrono::duration<double> took = std::chrono::steady_clock::now() - before;
    slowest_publish_s = std::max(slowest_publish_s, took.count());
    // Paces the publisher to the fast reader (the test's pacing, not publish's): the fast
    // client's own queue must not overflow, while the slow one's does.
    while (f - received.load() > 100 && in_order.load()) std::this_thread::yield();
  }
  const std::chrono::duration<double> publish_s = std::chrono::steady_clock::now() - t0;
  reader.join();
  EXPECT_TRUE(in_order.load());
  EXPECT_EQ(received.load(), kFrames);
  const IgtlServerStats during = server->stats();
  // The slow client is behind by more than its queue: its oldest messages went (or it is gone).
  EXPECT_TRUE(during.messages_dropped > 0 || during.clients_dropped_slow == 1);
  // After max_backlog_s behind it is disconnected; the fast client stays.
  ASSERT_TRUE(eventually([&] { return server->stats().clients_dropped_slow == 1; }));
  EXPECT_TRUE(slow.closed_by_server());
  const IgtlServerStats after = server->stats();
  EXPECT_EQ(after.clients, 1);
  EXPECT_EQ(after.clients_dropped_bad, 0);
  EXPECT_LT(slowest_publish_s, 1.0);  // generous: a blocking publish would wait for the reader
  std::printf(
      "slow client: %d frames published in %.3f s (slowest publish %.3f ms); sent %ld, "
      "dropped %ld, clients dropped slow %ld\n",
      kFrames, publish_s.count(), 1e3 * slowest_publish_s, after.messages_sent,
      after.messages_dropped, after.clients_dropped_slow);
  server->publish(string_frame(kFrames));
  auto last = fast.receive();
  ASSERT_TRUE(last);
  EXPECT_EQ(index_of(*last), kFrames);
}

Bytes random_garbage() {
  std::mt19937 rng(20261224);
  std::uniform_int_distribution<int> byte(0, 255);
  Bytes out(4096);
  for (auto& b : out) b = static_cast<std::uint8_t>(byte(rng));
  out[0] = 0x7f;  // a header version nobody uses, whatever the seed gives
  return out;
}

Bytes huge_body_header() {
  igtl::GetStatusMessage::Pointer request = igtl::GetStatusMessage::New();
  request->Pack();
  const auto* p = static_cast<const std::uint8_t*>(request->GetPackPointer());
  Bytes out(p, p + request->GetPackSize());
  be_write(out.data() + 42, std::uint64_t{1} << 63, 8);
  return out;
}

Bytes wrong_crc_message() {
  igtl::StringMessage::Pointer message = igtl::StringMessage::New();
  message->SetDeviceName("Evil");
  message->SetString("a string with one byte flipped");
  message->Pack();
  const auto* p = static_cast<const std::uint8_t*>(message->GetPackPointer());
  Bytes out(p, p + message->GetPackSize());
  out.at(58 + 4 + 3) ^= 0x20;  // a byte of the text
  return out;
}

struct Garbage {
  const char* what;
  Bytes (*bytes)();
  const char* error_names;  ///< what the server's reason must mention
};

class IgtlServerGarbage : public ::testing::TestWithParam<Garbage> {};

TEST_P(IgtlServerGarbage, TheSenderAloneIsDisconnectedAndTheOthersGoOnReceiving) {
  auto server = start_server();
  ASSERT_TRUE(server);
  TestClient good(server->port());
  TestClient bad(server->port());
  ASSERT_TRUE(wait_clients(*server, 2));
  server->publish(string_frame(0));
  ASSERT_TRUE(bad.send(GetParam().bytes()));
  ASSERT_TRUE(eventually([&] { return server->stats().clients_dropped_bad == 1; }));
  EXPECT_TRUE(bad.closed_by_server());
  const IgtlServerStats stats = server->stats();
  EXPECT_EQ(stats.clients, 1);
  EXPECT_NE(stats.last_bad_client_error.find(GetParam().error_names), std::string::npos)
      << stats.last_bad_client_error;
  for (int f = 1; f <= 5; ++f) server->publish(string_frame(f));
  for (int f = 0; f <= 5; ++f) {
    auto got = good.receive();
    ASSERT_TRUE(got) << "frame " << f;
    EXPECT_EQ(index_of(*got), f);
  }
  // The server still accepts and serves new clients.
  TestClient later(server->port());
  ASSERT_TRUE(wait_clients(*server, 2));
  server->publish(string_frame(6));
  auto got = later.receive();
  ASSERT_TRUE(got);
  EXPECT_EQ(index_of(*got), 6);
}

INSTANTIATE_TEST_SUITE_P(Kinds, IgtlServerGarbage,
                         ::testing::Values(Garbage{"RandomBytes", random_garbage, "version"},
                                           Garbage{"BodySize2To63", huge_body_header,
                                                   "body size 9223372036854775808"},
                                           Garbage{"WrongCrc", wrong_crc_message, "CRC"}),
                         [](const auto& test) { return std::string(test.param.what); });

TEST(IgtlServer, ListensOn127001OnlyNotOnOtherLocalAddresses) {
  auto server = start_server();
  ASSERT_TRUE(server);
  EXPECT_EQ(server->address(), "127.0.0.1:" + std::to_string(server->port()));
  // The kernel's table of listening TCP sockets: the port is bound to 127.0.0.1 alone.
  std::ifstream table("/proc/net/tcp");
  ASSERT_TRUE(table.good());
  std::vector<std::string> bound;
  std::string line;
  char port_hex[8];
  std::snprintf(port_hex, sizeof port_hex, ":%04X", server->port());
  while (std::getline(table, line)) {
    std::istringstream fields(line);
    std::string slot, local, remote, state;
    fields >> slot >> local >> remote >> state;
    if (state == "0A" && local.size() > 5 && local.substr(local.size() - 5) == port_hex) {
      bound.push_back(local.substr(0, local.size() - 5));
    }
  }
  EXPECT_EQ(bound, std::vector<std::string>{"0100007F"});  // 127.0.0.1, little-endian hex
  // Another loopback address of this machine reaches nothing on that port.
  const int probe = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(probe, 0);
  sockaddr_in other{};
  other.sin_family = AF_INET;
  other.sin_port = htons(static_cast<std::uint16_t>(server->port()));
  ::inet_pton(AF_INET, "127.0.0.2", &other.sin_addr);
  EXPECT_NE(::connect(probe, reinterpret_cast<sockaddr*>(&other), sizeof other), 0);
  ::close(probe);
}

TEST(IgtlServer, StartOnAPortInUseFailsNamingThePort) {
  auto first = start_server();
  ASSERT_TRUE(first);
  IgtlServerOptions options;
  options.port = first->port();
  auto second = IgtlServer::start(options);
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.error().find(":" + std::to_string(first->port())), std::string::npos)
      << second.error();
  EXPECT_NE(second.error().find("in use"), std::string::npos) << second.error();
}

TEST(IgtlServer, BadOptionsAreRefusedNamingTheField) {
  IgtlServerOptions options;
  options.port = 0;
  options.listen = "not-an-address";
  auto bad_address = IgtlServer::start(options);
  ASSERT_FALSE(bad_address.ok());
  EXPECT_NE(bad_address.error().find("not-an-address"), std::string::npos) << bad_address.error();
  options.listen = "localhost";
  options.header_version = 3;
  auto bad_version = IgtlServer::start(options);
  ASSERT_FALSE(bad_version.ok());
  EXPECT_NE(bad_version.error().find("header_version"), std::string::npos);
  options.header_version = 2;
  auto good = IgtlServer::start(options);
  ASSERT_TRUE(good.ok()) << good.error();
  EXPECT_EQ((*good)->address(), "127.0.0.1:" + std::to_string((*good)->port()));
}

TEST(IgtlServer, ConnectionsBeyondMaxClientsAreClosedAtOnce) {
  IgtlServerOptions options;
  options.max_clients = 2;
  auto server = start_server(options);
  ASSERT_TRUE(server);
  TestClient a(server->port());
  TestClient b(server->port());
  ASSERT_TRUE(wait_clients(*server, 2));
  TestClient refused(server->port());
  EXPECT_TRUE(refused.closed_by_server());
  EXPECT_EQ(server->stats().clients_refused, 1);
  EXPECT_EQ(server->client_count(), 2);
}

TEST(IgtlServer, DestroyingTheServerClosesItsClientsAndItsPort) {
  auto server = start_server();
  ASSERT_TRUE(server);
  const int port = server->port();
  TestClient client(port);
  ASSERT_TRUE(wait_clients(*server, 1));
  server.reset();
  EXPECT_TRUE(client.closed_by_server());
  TestClient after(port);
  EXPECT_FALSE(after.connected());
}

}  // namespace
}  // namespace tofnav::net
