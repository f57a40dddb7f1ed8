// berann-sim: a route (GPX or GeoJSON) -> a drive folder (drive.nmea, drive.candump,
// vehicle.dbc, vehicle.json, truth.csv, route.gpx) that berann-nav --drive replays.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <berann/geo/route_file.hpp>
#include "sim/drive_synth.hpp"

namespace {

int run(int argc, char** argv) {
  CLI::App app{
      "berann-sim: synthesise a drive (GNSS NMEA, CAN candump through a DBC, truth) from a route"};
  std::string route_path;
  std::string out_dir = "out/drive";
  berann::sim::SimConfig c;
  std::vector<std::string> outages;
  std::string yaw = "yaw_rate";
  double max_speed_kmh = c.max_speed_mps * 3.6;
  app.add_option("route", route_path,
                 "route file (.gpx with <rte> or <trk>, or .geojson LineString)")
      ->required();
  app.add_option("-o,--out", out_dir, "drive folder to write")->capture_default_str();
  app.add_option("--seed", c.seed, "random seed")->capture_default_str();
  app.add_option("--gnss-hz", c.gnss_rate_hz, "GNSS rate (1, 5 or 10 Hz)")
      ->check(CLI::IsMember({1.0, 5.0, 10.0}))
      ->capture_default_str();
  app.add_option("--gnss-sigma", c.gnss_sigma_m, "GNSS white noise per axis, m")
      ->capture_default_str();
  app.add_option("--bias-sigma", c.gnss_bias_sigma_m, "GNSS slow bias per axis, m")
      ->capture_default_str();
  app.add_option("--multipath-per-min", c.multipath_per_min, "multipath outlier epochs per minute")
      ->capture_default_str();
  app.add_option("--multipath-m", c.multipath_jump_m, "multipath jump, m")->capture_default_str();
  app.add_option("--outage", outages,
                 "GNSS outage START:DURATION in seconds from the start (repeatable)");
  app.add_option("--can-hz", c.can_rate_hz, "CAN rate, 50..100 Hz")
      ->check(CLI::Range(50.0, 100.0))
      ->capture_default_str();
  app.add_option("--can-stop-after", c.can_stop_after_s,
                 "no CAN after this many seconds (-1: never)")
      ->capture_default_str();
  app.add_option("--yaw-source", yaw, "what vehicle.json tells the filter to use for yaw")
      ->check(CLI::IsMember({"yaw_rate", "steering", "wheel_speeds"}))
      ->capture_default_str();
  app.add_option("--max-speed-kmh", max_speed_kmh, "top speed")->capture_default_str();
  app.add_option("--stop-at", c.stops_at_m, "extra stops at these distances along the route, m");
  CLI11_PARSE(app, argc, argv);

  c.max_speed_mps = max_speed_kmh / 3.6;
  c.yaw_source = yaw == "steering"       ? berann::YawSource::steering
                 : yaw == "wheel_speeds" ? berann::YawSource::wheel_speeds
                                         : berann::YawSource::yaw_rate;
  for (const std::string& o : outages) {
    berann::sim::Outage w;
    if (std::sscanf(o.c_str(), "%lf:%lf", &w.start_s, &w.duration_s) != 2 || w.duration_s <= 0.0) {
      std::fprintf(stderr,
                   "berann-sim: --outage %s: expected START:DURATION in seconds, e.g. 60:30\n",
                   o.c_str());
      return 2;
    }
    c.outages.push_back(w);
  }
  berann::Result<berann::Route> route = berann::load_route(route_path);
  if (!route.ok()) {
    std::fprintf(stderr, "berann-sim: %s\n", route.error().message.c_str());
    return 1;
  }
  for (const std::string& w : route->warnings)
    std::fprintf(stderr, "berann-sim: warning: %s\n", w.c_str());
  berann::Result<berann::sim::SimDrive> drive = berann::sim::synthesize_drive(*route, c);
  if (!drive.ok()) {
    std::fprintf(stderr, "%s\n", drive.error().message.c_str());
    return 1;
  }
  if (berann::Status st = berann::sim::write_drive_folder(*drive, out_dir); !st.ok()) {
    std::fprintf(stderr, "berann-sim: %s\n", st.error().message.c_str());
    return 1;
  }
  std::printf(
      "berann-sim: %s -> %s: %.0f m in %.0f s, %zu NMEA sentences (%d multipath, %d outage "
      "epochs), %zu CAN frames\n",
      route->name.empty() ? route_path.c_str() : route->name.c_str(), out_dir.c_str(),
      drive->length_m, drive->duration_s, drive->nmea.size(), drive->multipath_epochs,
      drive->outage_epochs, drive->can.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // The last resort: a library that throws (allocation, a JSON type) ends in one line.
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "berann-sim: internal error: %s\n", e.what());
    return 1;
  }
}
