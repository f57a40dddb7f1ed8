#include <berann/pose/input_pump.hpp>

#include <array>

namespace berann {

namespace {

// Reads what `stream` has waiting (at most max_reads reads) and hands each chunk to `take`.
template <typename Take>
Result<std::size_t> pump_bytes(ByteStream& stream, int max_reads, Take&& take) {
  std::array<char, 512> buf;
  std::size_t total = 0;
  for (int i = 0; i < max_reads; ++i) {
    Result<std::size_t> n = stream.read_some(buf);
    if (!n.ok()) return n.error();
    if (*n == 0) break;
    take(std::string_view(buf.data(), *n));
    total += *n;
  }
  return total;
}

}  // namespace

Result<std::size_t> pump_nmea(ByteStream& stream, PoseSession& session, double now_s,
                              int max_reads) {
  return pump_bytes(stream, max_reads,
                    [&](std::string_view bytes) { session.on_nmea_bytes(now_s, bytes); });
}

Result<std::size_t> pump_gpsd(ByteStream& stream, GpsdReader& reader, PoseSession& session,
                              double now_s, int max_reads) {
  return pump_bytes(stream, max_reads, [&](std::string_view bytes) {
    reader.add_bytes(now_s, bytes,
                     [&](const GnssFix& fix) { session.on_gnss_fix(fix.received_s, fix); });
  });
}

Result<std::size_t> pump_can(CanFrameSource& source, PoseSession& session, int max_reads) {
  std::array<TimedCanFrame, 64> buf;
  std::size_t total = 0;
  for (int i = 0; i < max_reads; ++i) {
    Result<std::size_t> n = source.read_frames(buf);
    if (!n.ok()) return n.error();
    for (std::size_t k = 0; k < *n; ++k) session.on_can_frame(buf[k].t_s, buf[k].frame);
    total += *n;
    if (*n < buf.size()) break;
  }
  return total;
}

Result<std::size_t> pump_gpio(GpioEventSource& source, PoseSession& session) {
  std::array<GpioEvent, 16> buf;
  Result<std::size_t> n = source.read_events(buf);
  if (!n.ok()) return n.error();
  for (std::size_t k = 0; k < *n; ++k) session.on_gpio(buf[k]);
  return *n;
}

}  // namespace berann
