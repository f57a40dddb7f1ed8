// live_drive_feeder: stands in for a car's GNSS receiver and CAN bus while a command runs.
// It opens a pty (the receiver's tty) and a SOCK_SEQPACKET socketpair (a CAN_RAW socket's
// records), writes the simulator's vehicle.dbc and vehicle.json into --out, starts the
// command with {gnss} replaced by the pty's name and {can_fd} by the inherited socket end,
// waits until --wait-for exists (the command is reading), then streams in real time a vehicle
// on a circle of --radius metres at --speed m/s, starting east: GGA + RMC at --gnss-hz with
// valid checksums, VEHICLE_DYNAMICS (speed, yaw rate, gear D) at --can-hz, plus one sentence
// with a bad checksum and one CAN error frame (the counters must see them). At --can-stop
// seconds it closes the CAN socket and at --gnss-stop the pty (devices that vanish). It exits
// with the command's status once the command ends.
//
//   live_drive_feeder --out DIR [--speed 10] [--radius 200] [--gnss-hz 5] [--can-hz 50]
//       [--can-stop S] [--gnss-stop S] [--wait-for FILE] -- COMMAND ARGS...
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <pty.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include <berann/geo/local_frame.hpp>
#include <berann/input/dbc.hpp>
#include <berann/input/nmea.hpp>
#include <berann/input/vehicle_profile.hpp>
#include "sim/drive_synth.hpp"

namespace {

using namespace berann;

struct Options {
  std::string out;
  double speed_mps = 10.0;
  double radius_m = 200.0;
  double gnss_hz = 5.0;
  double can_hz = 50.0;
  double can_stop_s = 1e9;
  double gnss_stop_s = 1e9;
  std::string wait_for;
  std::vector<std::string> command;
};

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

int fail(const std::string& what) {
  std::fprintf(stderr, "live_drive_feeder: %s\n", what.c_str());
  return 2;
}

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--") {
      o.command.assign(argv + i + 1, argv + argc);
      break;
    }
    if (i + 1 >= argc) return false;
    const char* v = argv[++i];
    if (a == "--out") {
      o.out = v;
    } else if (a == "--wait-for") {
      o.wait_for = v;
    } else if (a == "--speed") {
      o.speed_mps = std::atof(v);
    } else if (a == "--radius") {
      o.radius_m = std::atof(v);
    } else if (a == "--gnss-hz") {
      o.gnss_hz = std::atof(v);
    } else if (a == "--can-hz") {
      o.can_hz = std::atof(v);
    } else if (a == "--can-stop") {
      o.can_stop_s = std::atof(v);
    } else if (a == "--gnss-stop") {
      o.gnss_stop_s = std::atof(v);
    } else {
      return false;
    }
  }
  return !o.out.empty() && !o.command.empty() && o.speed_mps > 0.0 && o.radius_m > 0.0 &&
         o.gnss_hz > 0.0 && o.can_hz > 0.0;
}

// The vehicle on the circle at drive time tau: ENU position (centre at (0, R), turning left)
// and ENU yaw.
struct State {
  double e_m, n_m, yaw_enu_rad;
};
State state_at(const Options& o, double tau) {
  const double a = o.speed_mps * tau / o.radius_m;
  return {o.radius_m * std::sin(a), o.radius_m * (1.0 - std::cos(a)), a};
}

std::string utc_time_field(double tau) {
  const double tod = 10 * 3600 + 15 * 60 + tau;  // 10:15:00 UTC on 14 May 2026
  const int hh = static_cast<int>(tod / 3600.0);
  const int mm = static_cast<int>((tod - hh * 3600) / 60.0);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02d%02d%05.2f", hh, mm, tod - hh * 3600 - mm * 60);
  return buf;
}

std::string epoch_sentences(const Options& o, const LocalFrame& frame, double tau) {
  const State s = state_at(o, tau);
  const GeoPoint g = frame.to_geo({s.e_m, s.n_m, 0.0});
  const std::string time = utc_time_field(tau);
  const std::string lat = sim::nmea_angle_field(g.lat_deg, 2, 'N', 'S');
  const std::string lon = sim::nmea_angle_field(g.lon_deg, 3, 'E', 'W');
  double course_deg = std::fmod(90.0 - s.yaw_enu_rad * 180.0 / std::numbers::pi, 360.0);
  if (course_deg < 0.0) course_deg += 360.0;
  char motion[64];
  std::snprintf(motion, sizeof motion, "%.3f,%.2f", o.speed_mps / 0.514444, course_deg);
  return nmea_with_checksum("GPRMC," + time + ",A," + lat + "," + lon + "," + motion +
                            ",140526,,,A") +
         "\r\n" +
         nmea_with_checksum("GPGGA," + time + "," + lat + "," + lon + ",1,12,0.8,0.0,M,0.0,M,,") +
         "\r\n";
}

// Writes all of `bytes` to the non-blocking pty master; false when the buffer is full.
bool write_all(int fd, const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

bool send_can(int fd, const CanFrame& f, bool error_frame = false) {
  can_frame raw{};
  raw.can_id = error_frame ? (CAN_ERR_FLAG | CAN_ERR_BUSERROR) : f.id;
  raw.len = f.len;
  std::memcpy(raw.data, f.data.data(), f.len);
  return ::write(fd, &raw, sizeof raw) == static_cast<ssize_t>(sizeof raw);
}

void cloexec(int fd) {
  (void)::fcntl(fd, F_SETFD, FD_CLOEXEC);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, o))
    return fail(
        "usage: live_drive_feeder --out DIR [--speed M/S] [--radius M] [--gnss-hz HZ] "
        "[--can-hz HZ] [--can-stop S] [--gnss-stop S] [--wait-for FILE] -- COMMAND ARGS...");

  // The vehicle: the simulator's DBC and profile (yaw from the yaw-rate signal).
  const VehicleProfile profile = sim::sim_vehicle_profile(YawSource::yaw_rate);
  Result<DbcDatabase> dbc = DbcDatabase::parse(sim::sim_dbc_text(), "vehicle.dbc");
  if (!dbc.ok()) return fail(dbc.error().message);
  Result<VehicleCodec> codec = VehicleCodec::create(profile, *dbc);
  if (!codec.ok()) return fail(codec.error().message);
  std::ofstream(o.out + "/vehicle.dbc") << sim::sim_dbc_text();
  std::ofstream(o.out + "/vehicle.json") << vehicle_profile_to_json(profile);

  int master = -1, slave = -1;
  char pty_name[128];
  if (::openpty(&master, &slave, pty_name, nullptr, nullptr) != 0)
    return fail(std::string("openpty: ") + std::strerror(errno));
  cloexec(master);
  cloexec(slave);
  (void)::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);
  int pair[2];
  if (::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, pair) != 0)
    return fail(std::string("socketpair: ") + std::strerror(errno));
  int can_writer = pair[1];
  cloexec(can_writer);
  (void)::fcntl(can_writer, F_SETFL, ::fcntl(can_writer, F_GETFL) | O_NONBLOCK);

  std::vector<std::string> args;
  for (std::string a : o.command) {
    for (const auto& [key, value] :
         {std::pair<std::string, std::string>{"{gnss}", pty_name},
          std::pair<std::string, std::string>{"{can_fd}", std::to_string(pair[0])}})
      if (const std::size_t at = a.find(key); at != std::string::npos)
        a.replace(at, key.size(), value);
    args.push_back(std::move(a));
  }
  const pid_t child = ::fork();
  if (child < 0) return fail(std::string("fork: ") + std::strerror(errno));
  if (child == 0) {
    std::vector<char*> argv_child;
    for (std::string& a : args) argv_child.push_back(a.data());
    argv_child.push_back(nullptr);
    ::execvp(argv_child[0], argv_child.data());
    std::fprintf(stderr, "live_drive_feeder: execvp(%s): %s\n", argv_child[0],
                 std::strerror(errno));
    ::_exit(127);
  }
  ::close(pair[0]);

  int status = 0;
  auto child_done = [&] { return ::waitpid(child, &status, WNOHANG) == child; };
  // Stream only once the command reads its inputs (a receiver's backlog is not the test).
  const double wait_until = now_s() + 45.0;
  struct stat st {};
  bool ended = false;
  while (!o.wait_for.empty() && ::stat(o.wait_for.c_str(), &st) != 0) {
    if ((ended = child_done())) break;
    if (now_s() > wait_until) {
      ::kill(child, SIGTERM);
      (void)::waitpid(child, &status, 0);
      return fail(o.wait_for + " did not appear within 45 s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }

  const LocalFrame frame(GeoPoint{52.0116, 4.3571, 0.0});
  const DbcMessage* dynamics = codec->message_of(VehicleSignal::speed);
  const double t0 = now_s();
  long epochs = 0, frames = 0, dropped = 0;
  while (!ended && !(ended = child_done())) {
    const double tau = now_s() - t0;
    while (master >= 0 && epochs / o.gnss_hz <= tau) {
      const double at = epochs / o.gnss_hz;
      std::string bytes = epoch_sentences(o, frame, at);
      if (epochs == 3) bytes += "$GPGGA,bad checksum*00\r\n";
      if (!write_all(master, bytes)) ++dropped;
      ++epochs;
    }
    while (can_writer >= 0 && frames / o.can_hz <= tau) {
      CanFrame f;
      f.id = dynamics->id;
      f.len = static_cast<std::uint8_t>(dynamics->dlc);
      (void)codec->encode(VehicleSignal::speed, o.speed_mps, f);
      (void)codec->encode(VehicleSignal::yaw_rate, o.speed_mps / o.radius_m, f);
      (void)codec->encode_gear(Gear::drive, f);
      if (!send_can(can_writer, f)) ++dropped;
      if (frames == 50 && !send_can(can_writer, f, true)) ++dropped;
      ++frames;
    }
    if (can_writer >= 0 && tau >= o.can_stop_s) {
      ::close(can_writer);
      can_writer = -1;
    }
    if (master >= 0 && tau >= o.gnss_stop_s) {
      ::close(master);
      ::close(slave);
      master = slave = -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  std::fprintf(stderr,
               "live_drive_feeder: %ld GNSS epochs, %ld CAN frames, %ld dropped in %.1f s\n",
               epochs, frames, dropped, now_s() - t0);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 2;
}
