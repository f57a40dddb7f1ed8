/// @file
/// Pumps live sources into a PoseSession: whatever a ByteStream (GNSS serial or gpsd), a
/// CanFrameSource (SocketCAN) or a GpioEventSource has waiting, without blocking and without
/// allocating (fixed buffers). This is the live twin of DriveReplay::step_until; both end in
/// the same PoseSession calls. Errors are the source's (they name the device and the call).
#pragma once

#include <berann/core/result.hpp>
#include <berann/input/gpsd_json.hpp>
#include <berann/pose/input_sources.hpp>
#include <berann/pose/pose_session.hpp>

namespace berann {

/// Reads what is waiting (at most max_reads reads) and hands it on stamped with now_s.
/// Returns the number of bytes / frames / events handed on.
Result<std::size_t> pump_nmea(ByteStream& stream, PoseSession& session, double now_s,
                              int max_reads = 16);
/// gpsd's JSON reports on `stream` (its socket), through `reader`, into the session.
Result<std::size_t> pump_gpsd(ByteStream& stream, GpsdReader& reader, PoseSession& session,
                              double now_s, int max_reads = 16);
Result<std::size_t> pump_can(CanFrameSource& source, PoseSession& session, int max_reads = 16);
Result<std::size_t> pump_gpio(GpioEventSource& source, PoseSession& session);

}  // namespace berann
