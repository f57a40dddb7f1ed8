// A synthesized drive (berann-sim's synthesis) handed to a PoseSession as the live pumps hand
// it on: the NMEA sentences and CAN frames that arrived up to a time, in the order they
// arrived, each counted; and the view and pose session such a drive runs through. Shared by
// the suites that drive the frame loop (soak, pacing).
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>

#include <memory>

#include <berann/input/dbc.hpp>
#include <berann/pose/pose_session.hpp>
#include <berann/view/navigation_view.hpp>
#include "bench_view_common.hpp"
#include "sim/drive_synth.hpp"

namespace berann::bench {

class DriveFeed {
 public:
  DriveFeed(const sim::SimDrive& drive, PoseSession& session) : drive_(drive), session_(session) {}

  void feed_until(double utc_s) {
    constexpr double kNever = std::numeric_limits<double>::infinity();
    for (;;) {
      const double t_nmea =
          next_nmea_ < drive_.nmea.size() ? drive_.nmea[next_nmea_].first : kNever;
      const double t_can = next_can_ < drive_.can.size() ? drive_.can[next_can_].time_s : kNever;
      if (std::min(t_nmea, t_can) > utc_s) break;
      if (t_nmea <= t_can) {
        session_.on_nmea_bytes(t_nmea, drive_.nmea[next_nmea_++].second + "\r\n");
        ++sentences_fed;
        if (t_nmea != last_epoch_s_) ++epochs_fed;  // an epoch's sentences share its time
        last_epoch_s_ = t_nmea;
      } else {
        session_.on_can_frame(t_can, drive_.can[next_can_++].frame);
        ++can_fed;
      }
    }
  }

  // Counts, not lists: the soak watches the heap, and a list growing beside the frame loop
  // would scatter its nodes through it.
  std::uint64_t sentences_fed = 0, can_fed = 0, epochs_fed = 0;

 private:
  const sim::SimDrive& drive_;
  PoseSession& session_;
  std::size_t next_nmea_ = 0, next_can_ = 0;
  double last_epoch_s_ = std::numeric_limits<double>::quiet_NaN();
};

// A NavigationView with `options` on the city of `setup` with the drive's route, and a
// PoseSession with the drive's vehicle (its DBC and profile) matching that route.
struct FrameLoop {
  std::unique_ptr<NavigationView> view;
  std::unique_ptr<PoseSession> session;
};
inline Result<FrameLoop> start_frame_loop(FrameLoopSetup& setup, const ViewOptions& options,
                                          const sim::SimDrive& drive) {
  auto view = NavigationView::create(*setup.device, options);
  if (!view) return view.error();
  if (Status s = (*view)->load_scene_pack(setup.city.pack_dir); !s.ok()) return s.error();
  if (Status s = (*view)->set_route(drive.route); !s.ok()) return s.error();
  auto dbc = DbcDatabase::parse(drive.dbc_text, "sim.dbc");
  if (!dbc) return dbc.error();
  auto codec = VehicleCodec::create(drive.profile, *dbc);
  if (!codec) return codec.error();
  PoseSessionConfig pc;
  pc.origin = (*view)->origin();
  FrameLoop loop;
  loop.session = std::make_unique<PoseSession>(pc, std::move(*codec), drive.route);
  loop.view = std::move(view).value();
  return loop;
}

}  // namespace berann::bench
