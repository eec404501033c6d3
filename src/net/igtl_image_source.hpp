#pragma once
// A live FrameSource fed by an OpenIGTLink server's IMAGE messages (PLUS Server streaming a
// depth camera, or any device server): igtl://HOST:PORT?depth=NAME[&amplitude=NAME].
//
//   auto source = IgtlImageSource::open(*parse_igtl_uri(uri), calibration.rig, {});
//   while (auto frame = (*source)->next()) { ... }   // until a limit, a stop or the server goes
//
// IMAGE carries no intrinsics: the rig (camera model, depth unit) comes from the caller, and
// every depth image must have its depth camera's size. A frame's t_ms is its IMAGE timestamp
// after the first frame's; its index counts the frames delivered. When the connection drops,
// the source reconnects with back-off; frames sent meanwhile are missing (a gap in t_ms, no
// frame delivered), never filled with a repeated frame, and a frame whose timestamp is not after
// the last delivered one is dropped as an Error.

#include <atomic>
#include <chrono>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "camera/rig.hpp"
#include "net/igtl_image_pairing.hpp"
#include "net/igtl_input_parser.hpp"
#include "net/igtl_socket.hpp"
#include "net/igtl_source_uri.hpp"
#include "sensor/frame_source.hpp"

namespace tofnav::net {

struct IgtlSourceOptions {
  double reconnect_s = 5;          ///< without a connection this long (also at open), the end, s
  int max_frames = 0;              ///< stop after this many frames (0 = no limit)
  double duration_s = 0;           ///< stop this long after open (0 = no limit), s
  double first_retry_ms = 100;     ///< back-off: first wait between connection attempts, ms ...
  double max_retry_ms = 2000;      ///< ... doubled up to this, ms
  int connect_timeout_ms = 1000;   ///< one connection attempt, ms
  double pair_tolerance_ms = 0.5;  ///< depth and amplitude this close are one frame
  std::size_t max_body_bytes = 64u << 20;   ///< a larger message breaks the stream, bytes
  const std::atomic<bool>* stop = nullptr;  ///< when set (SIGINT), next() ends the stream
  /// Connection events in words ("connected to ...", "disconnected: ...; reconnecting").
  std::function<void(const std::string&)> on_event;
};

class IgtlImageSource final : public sensor::FrameSource {
 public:
  /// Connects (retrying for options.reconnect_s); the error names the URI and the reason.
  static Result<std::unique_ptr<IgtlImageSource>> open(IgtlSourceUri uri, camera::Rig rig,
                                                       IgtlSourceOptions options);
  ~IgtlImageSource() override;

  const sensor::SourceInfo& info() const override { return info_; }
  /// The next frame; an Error for a malformed or unusable IMAGE (the stream goes on) or a broken
  /// stream (then the source reconnects); nullopt at a limit, a stop, or no reconnect in time.
  std::optional<Result<sensor::Frame>> next() override;

  int connections() const { return connections_; }  ///< successful connections so far
  std::size_t unpaired_dropped() const { return pairer_.dropped(); }

 private:
  using Clock = std::chrono::steady_clock;
  IgtlImageSource(IgtlSourceUri uri, camera::Rig rig, IgtlSourceOptions options);
  bool should_stop() const;
  bool connect_until(Clock::time_point deadline, std::string& last_error);
  void disconnect(const std::string& why);
  Status receive(bool& bad_bytes);
  std::optional<Result<sensor::Frame>> take(const IgtlIncomingMessage& message);
  Result<sensor::Frame> make_frame(IgtlImagePair pair);
  void event(const std::string& text) const;

  IgtlSourceUri uri_;
  IgtlSourceOptions options_;
  sensor::SourceInfo info_;
  IgtlFd fd_;
  std::unique_ptr<IgtlInputParser> parser_;
  IgtlImagePairer pairer_;
  std::deque<IgtlIncomingMessage> inbox_;
  std::vector<std::uint8_t> buffer_;
  Clock::time_point opened_, disconnected_at_;
  std::optional<double> first_t_s_, last_t_s_;
  int delivered_ = 0, connections_ = 0;
  bool ended_ = false;
  std::optional<std::string> broken_;  ///< a broken stream, reported after the inbox
};

}  // namespace tofnav::net
