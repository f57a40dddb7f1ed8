// Drive synthesis for berann-sim, the pose tests and the pose benchmark: from a route, a
// kinematically consistent drive (a speed profile that slows for curves and stops at both
// ends and at chosen places), GNSS at 1/5/10 Hz with white noise, a slow Gauss-Markov bias,
// multipath jumps and outage windows, written as NMEA; CAN at 50-100 Hz encoded through the
// DBC it writes and the vehicle profile (speed with a scale error, yaw rate with a bias,
// steering angle, wheel speeds, gear); and the ground truth. Seeded: the same config gives
// the same drive. It does not filter anything.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <glm/vec2.hpp>

#include <berann/core/result.hpp>
#include <berann/geo/route_file.hpp>
#include <berann/input/candump.hpp>
#include <berann/input/vehicle_profile.hpp>

namespace berann::sim {

struct Outage {
  double start_s = 0.0;  // from the start of the drive
  double duration_s = 0.0;
};

struct SimConfig {
  std::uint32_t seed = 1;
  double start_utc_s = 1778753700.0;  // 2026-05-14 10:15:00 UTC
  // GNSS
  double gnss_rate_hz = 5.0;
  double gnss_sigma_m = 2.0;       // white noise per axis
  double gnss_bias_sigma_m = 1.0;  // slow bias per axis (Gauss-Markov)
  double gnss_bias_tau_s = 60.0;
  double multipath_per_min = 1.0;  // outlier epochs per minute
  double multipath_jump_m = 50.0;
  std::vector<Outage> outages;
  // CAN
  double can_rate_hz = 50.0;
  double speed_scale_error = 0.005;  // wheel radius error
  double speed_noise_mps = 0.05;
  double yaw_rate_bias_rps = 0.001;  // ~0.06 deg/s
  double yaw_rate_noise_rps = 0.005;
  double can_stop_after_s = -1.0;  // >= 0: no CAN frame after this time (a bus that stops)
  YawSource yaw_source = YawSource::yaw_rate;  // what vehicle.json tells the filter to use
  // Driving
  double max_speed_mps = 50.0 / 3.6;
  double lateral_accel_mps2 = 2.0;
  double accel_mps2 = 1.5;
  double decel_mps2 = 2.0;
  double dwell_s = 3.0;            // standing still at the start, the end and each stop
  std::vector<double> stops_at_m;  // extra stops along the route
  double smooth_m = 8.0;           // the driven path is the route smoothed over this
};

struct TruthRow {
  double t_s = 0.0;  // UTC seconds
  GeoPoint geo;
  double yaw_enu_rad = 0.0;  // ENU yaw, counter-clockwise from east
  double speed_mps = 0.0;
  double yaw_rate_rps = 0.0;
  double s_m = 0.0;
  bool outage = false;
};

// What was encoded into each VEHICLE_DYNAMICS / WHEEL_SPEEDS frame pair (physical SI values).
struct EncodedSample {
  double t_s = 0.0;
  double speed_mps = 0.0;
  double yaw_rate_rps = 0.0;
  double steering_rad = 0.0;
  double wheel_rl_mps = 0.0;
  double wheel_rr_mps = 0.0;
  Gear gear = Gear::drive;
};

struct SimDrive {
  Route route;
  std::vector<TruthRow> truth;                       // at the CAN rate
  std::vector<std::pair<double, std::string>> nmea;  // (UTC time, sentence)
  std::vector<CandumpLog::Entry> can;
  std::vector<EncodedSample> encoded;
  std::string dbc_text;
  VehicleProfile profile;
  int multipath_epochs = 0;
  std::vector<double> multipath_utc_s;  // the UTC time of each multipath epoch
  // The slow bias of each epoch with a fix, against the true heading then: what no filter can
  // take out (all of it off the route; its along-track part snapped onto the route).
  struct BiasSample {
    glm::dvec2 bias_m{0.0};
    double yaw_enu_rad = 0.0;
  };
  std::vector<BiasSample> gnss_bias;
  int outage_epochs = 0;
  double length_m = 0.0;
  double duration_s = 0.0;
};

// The DBC and profile the simulator's vehicle has.
std::string sim_dbc_text();
VehicleProfile sim_vehicle_profile(YawSource yaw_source);

// An NMEA latitude (deg_digits 2: "ddmm.mmmmmm,N") or longitude (3: "dddmm.mmmmmm,E") field.
std::string nmea_angle_field(double value_deg, int deg_digits, char positive, char negative);

// An NMEA UTC time field, "hhmmss.ss", of seconds since 1970.
std::string nmea_time_field(double utc_s);

Result<SimDrive> synthesize_drive(const Route& route, const SimConfig& config);

// The route `legs` times, there and back, as a car drives it: at each end it goes round a
// turning loop of `turn_radius_m` beyond the end (right 60 deg, left 300 deg, right 60 deg,
// as at the end of a cul-de-sac) and comes back along the route, never turning on the spot
// (a route that simply reversed would make the car turn 180 deg between two metres).
Route there_and_back(const Route& route, int legs, double turn_radius_m = 8.0);
// Writes drive.nmea, drive.candump, vehicle.dbc, vehicle.json, truth.csv and route.gpx.
Status write_drive_folder(const SimDrive& drive, const std::string& dir);

}  // namespace berann::sim
