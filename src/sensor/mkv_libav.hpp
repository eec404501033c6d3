#pragma once
// Private to sensor: libavformat / libavutil handles owned by unique_ptr, and their errors as
// text. Only the mkv reader and writer include it.

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/error.h>
}

#include <memory>
#include <string>

namespace tofnav::sensor::detail {

inline std::string av_error_text(int code) {
  char text[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, text, sizeof text);
  return text;
}

struct PacketFree {
  void operator()(AVPacket* p) const { av_packet_free(&p); }
};
using PacketPtr = std::unique_ptr<AVPacket, PacketFree>;

inline PacketPtr new_packet() {
  return PacketPtr(av_packet_alloc());
}

/// libav prints its warnings to stderr unless told otherwise; tofnav reports its own errors.
inline void quiet_libav() {
  av_log_set_level(AV_LOG_QUIET);
}

}  // namespace tofnav::sensor::detail
