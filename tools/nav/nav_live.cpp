#include "nav_live.hpp"

#include <fcntl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string_view>
#include <thread>

#include <glm/geometric.hpp>

#include <berann/core/log.hpp>
#include <berann/core/text_fields.hpp>
#include <berann/input/dbc.hpp>
#include <berann/input/vehicle_profile.hpp>
#include <berann/pose/input_pump.hpp>
#include <berann/pose/reconnecting_source.hpp>
#include "can/socketcan_source.hpp"
#include "gpsd/gpsd_client.hpp"
#include "serial/serial_port.hpp"

namespace berann::nav {
namespace {

// One live source: on an error it is closed and opened again once a second until it comes
// back (a device that cannot be reopened, an adopted descriptor, stays closed).
template <typename Source>
struct LiveSource {
  std::optional<ReconnectingSource<Source>> source;
  std::string name;   // "gnss /dev/ttyUSB0"
  std::string error;  // the last failure; empty while it never failed

  template <typename Opener>
  void open(std::unique_ptr<Source> first, Opener&& reopen, std::string source_name) {
    source.emplace(std::move(first), std::forward<Opener>(reopen), kRetryS);
    name = std::move(source_name);
  }
  Source* get(double now_s) { return source ? source->get(now_s) : nullptr; }
  void failed(const Error& e, double now_s) {
    error = e.message;
    source->failed(e, now_s);
    BERANN_LOG_WARN("%s: %s; opened again when it comes back, the other inputs carry on",
                    name.c_str(), error.c_str());
  }
  bool lost() const { return source && !source->connected(); }
  static constexpr double kRetryS = 1.0;
};

// An opener for ReconnectingSource<Base> from a platform open() returning Result<unique_ptr<T>>.
template <typename Base, typename Open>
auto reopener(Open open) {
  return [open]() -> Result<std::unique_ptr<Base>> {
    auto r = open();
    if (!r.ok()) return r.error();
    return std::unique_ptr<Base>(std::move(*r));
  };
}

// gpsd reconnects by itself (GpsdClient): held as it is, counted, never stopped.
struct GpsdInput {
  std::unique_ptr<GpsdClient> source;
  std::string name;
  std::string error;
  bool running() const { return source != nullptr; }
  bool lost() const { return false; }
};

class LiveVehiclePath final : public LivePath {
 public:
  LiveVehiclePath(PoseSession session, std::optional<Route> route, double start_s)
      : session_(std::move(session)), route_(std::move(route)), start_s_(start_s) {}

  LiveSource<ByteStream> gnss;
  GpsdInput gpsd;  // never stops: gpsd going away is counted and reconnected
  LiveSource<CanFrameSource> can;
  LiveSource<GpioEventSource> gpio;

  double start_time_s() const override { return start_s_; }
  std::optional<Route> route() const override { return route_; }
  const PoseEstimate& pose() const override { return session_.pose(); }

  bool step(double t_s, NavigationView& view) override {
    const double now_s = steady_now_s();
    if (ByteStream* s = gnss.get(now_s)) {
      const Result<std::size_t> n = pump_nmea(*s, session_, now_s);
      if (n.ok()) {
        gnss_bytes_ += *n;
      } else {
        gnss.failed(n.error(), now_s);
        session_.finish_nmea(now_s);  // the stream ended: its last epoch is complete
      }
    }
    if (gpsd.running()) pump_gpsd_source();
    if (CanFrameSource* s = can.get(now_s)) {
      const Result<std::size_t> n = pump_can(*s, session_);
      const CanSourceCounts& c = s->counts();  // this connection's, added to the earlier ones'
      can_counts_.frames = can_before_.frames + c.frames;
      can_counts_.error_frames = can_before_.error_frames + c.error_frames;
      can_counts_.short_reads = can_before_.short_reads + c.short_reads;
      if (!n.ok()) {
        can_before_ = can_counts_;
        can.failed(n.error(), now_s);
      }
    }
    if (GpioEventSource* s = gpio.get(now_s)) {
      if (const Result<std::size_t> n = pump_gpio(*s, session_); !n.ok())
        gpio.failed(n.error(), now_s);
    }
    view.set_pose(session_.advance_to(t_s));
    return true;
  }

  LiveCounts counts() const override {
    const PoseSessionCounts& s = session_.counts();
    LiveCounts c;
    c.gnss_bytes = gnss_bytes_ + (gpsd.running() ? gpsd.source->counts().bytes : 0);
    c.fixes = s.fixes;
    c.bad_sentences = s.nmea.bad_checksum + s.nmea.no_checksum + s.nmea.invalid;
    c.can_frames = can_counts_.frames;
    c.can_errors = can_counts_.error_frames + can_counts_.short_reads;
    c.gpio_events = s.gpio_events;
    for (const ReconnectCounts* r : {reconnects(gnss), reconnects(can), reconnects(gpio)})
      if (r) c.sources_failed += r->failures, c.sources_reopened += r->reopens;
    if (gpsd.running()) {
      c.gpsd_disconnects = gpsd.source->counts().disconnects;
      c.gpsd_reconnects = gpsd.source->counts().connects - 1;
      c.bad_sentences += gpsd_reader_.counts().bad;
    }
    return c;
  }

  std::string summary() const override {
    const LiveCounts c = counts();
    std::string out = "live:";
    auto add = [&out](const auto& src, const std::string& what) {
      if (src.name.empty()) return;
      out += " " + src.name + ": " + what;
      if (src.lost())
        out += " (stopped: " + src.error + ")";
      else if (!src.error.empty())
        out += " (reopened after: " + src.error + ")";
      out += ";";
    };
    add(gnss, std::to_string(c.gnss_bytes) + " bytes, " + std::to_string(c.fixes) + " fixes, " +
                  std::to_string(c.bad_sentences) + " bad sentences");
    add(gpsd, std::to_string(c.gnss_bytes) + " bytes, " + std::to_string(c.fixes) + " fixes, " +
                  std::to_string(c.bad_sentences) + " bad reports, " +
                  std::to_string(c.gpsd_disconnects) + " disconnects, " +
                  std::to_string(c.gpsd_reconnects) + " reconnects" +
                  (c.gpsd_disconnects > 0 ? " (" + gpsd.source->last_error() + ")" : ""));
    add(can, std::to_string(c.can_frames) + " frames, " + std::to_string(c.can_errors) + " errors");
    add(gpio, std::to_string(c.gpio_events) + " events");
    return out + " pose " + to_string(pose().status) + (pose().route.matched ? "+matched" : "");
  }

 private:
  void pump_gpsd_source() {
    GpsdClient& client = *gpsd.source;
    (void)pump_gpsd(client, gpsd_reader_, session_, steady_now_s());  // never an error
    if (client.counts().disconnects != gpsd_disconnects_seen_) {      // a line may be cut off
      gpsd_disconnects_seen_ = client.counts().disconnects;
      gpsd_reader_.reset();
    }
  }

  PoseSession session_;
  GpsdReader gpsd_reader_;
  std::uint64_t gpsd_disconnects_seen_ = 0;
  std::optional<Route> route_;
  double start_s_;
  std::uint64_t gnss_bytes_ = 0;
  CanSourceCounts can_counts_;  // the CAN source's, over all its connections
  CanSourceCounts can_before_;  // ... of the connections before this one

  template <typename Source>
  static const ReconnectCounts* reconnects(const LiveSource<Source>& s) {
    return s.source ? &s.source->counts() : nullptr;
  }
};

Result<VehicleCodec> open_codec(const LiveOptions& o) {
  Result<DbcDatabase> dbc = DbcDatabase::load(o.dbc_path);
  if (!dbc.ok()) return dbc.error();
  for (const std::string& w : dbc->warnings()) BERANN_LOG_WARN("%s", w.c_str());
  Result<VehicleProfile> profile = load_vehicle_profile(o.vehicle_path);
  if (!profile.ok()) return profile.error();
  Result<VehicleCodec> codec = VehicleCodec::create(*profile, *dbc);
  if (!codec.ok()) return Error{o.vehicle_path + ": " + codec.error().message};
  return codec;
}

// The adopted descriptor must be open; it is made non-blocking and close-on-exec.
Result<std::unique_ptr<CanFrameSource>> adopt_can_fd(int fd) {
  const std::string name = "can fd " + std::to_string(fd);
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0) return sys_error("--can-fd: fcntl(" + std::to_string(fd) + ", F_GETFL)");
  if (::fcntl(fd, F_SETFL, flags | O_NONBLOCK) != 0 || ::fcntl(fd, F_SETFD, FD_CLOEXEC) != 0)
    return sys_error("--can-fd: fcntl(" + std::to_string(fd) + ", F_SETFL)");
  return std::unique_ptr<CanFrameSource>(SocketCanSource::adopt(fd, name));
}

}  // namespace

Result<std::vector<GpioLineConfig>> parse_gpio_lines(const std::string& text) {
  static constexpr std::pair<std::string_view, GpioLine> kRoles[] = {
      {"day_night", GpioLine::day_night},
      {"reverse", GpioLine::reverse},
      {"view", GpioLine::view_button}};
  std::vector<GpioLineConfig> lines;
  std::string problem;
  text::for_each_field(text, ',', [&](std::string_view item) {
    item = text::trim(item);
    const std::size_t eq = item.find('=');
    const std::string_view role = eq == std::string_view::npos ? item : item.substr(0, eq);
    std::string_view offset =
        eq == std::string_view::npos ? std::string_view{} : item.substr(eq + 1);
    GpioLineConfig line;
    const auto* known = std::find_if(std::begin(kRoles), std::end(kRoles),
                                     [&](const auto& r) { return r.first == role; });
    if (offset.ends_with(":low")) {
      line.active_low = true;
      offset.remove_suffix(4);
    }
    const std::optional<std::uint64_t> n = text::to_uint(offset);
    if (known == std::end(kRoles) || !n || *n > 1023) {
      problem = "'" + std::string(item) + "': expected day_night=N, reverse=N or view=N";
      return false;
    }
    line.role = known->second;
    line.offset = static_cast<unsigned>(*n);
    if (std::any_of(lines.begin(), lines.end(),
                    [&](const auto& l) { return l.role == line.role; })) {
      problem = "'" + std::string(role) + "' given twice";
      return false;
    }
    lines.push_back(line);
    return true;
  });
  if (!problem.empty()) return Error{"--gpio-lines " + text + ": " + problem};
  if (lines.empty()) return Error{"--gpio-lines " + text + ": no line"};
  return lines;
}

Result<std::unique_ptr<LivePath>> live_path(const LiveOptions& o,
                                            const std::optional<GeoPoint>& scene_origin) {
  const bool can_wanted = !o.can_interface.empty() || o.can_fd >= 0;
  if (!o.can_interface.empty() && o.can_fd >= 0)
    return Error{"--can " + o.can_interface + " and --can-fd " + std::to_string(o.can_fd) +
                 ": give one CAN source"};
  if (o.vehicle_path.empty() != o.dbc_path.empty())
    return Error{"--vehicle and --dbc go together (the profile names the DBC's signals)"};
  if (can_wanted && o.vehicle_path.empty())
    return Error{"CAN input needs --vehicle and --dbc to decode its frames"};
  if (!o.gnss_device.empty() && !o.gpsd.empty())
    return Error{"--gnss " + o.gnss_device + " and --gpsd " + o.gpsd + ": give one GNSS source"};
  if (o.gnss_device.empty() && o.gpsd.empty() && !can_wanted)
    return Error{"live input needs --gnss, --gpsd or --can/--can-fd"};
  if (!o.gpio_chip.empty() && o.gpio_lines.empty())
    return Error{"--gpio-chip " + o.gpio_chip + " needs --gpio-lines"};

  std::optional<VehicleCodec> codec;
  if (!o.vehicle_path.empty()) {
    Result<VehicleCodec> c = open_codec(o);
    if (!c.ok()) return c.error();
    codec.emplace(std::move(*c));
  }
  std::optional<Route> route;
  if (!o.route_path.empty()) {
    Result<Route> r = load_route(o.route_path);
    if (!r.ok()) return r.error();
    route.emplace(std::move(*r));
  }
  PoseSessionConfig config;
  config.origin = scene_origin;
  PoseSession session(config, std::move(codec), route);
  auto path =
      std::make_unique<LiveVehiclePath>(std::move(session), std::move(route), steady_now_s());
  if (!o.gnss_device.empty()) {
    Result<std::unique_ptr<SerialPort>> port = SerialPort::open(o.gnss_device, o.gnss_baud);
    if (!port.ok()) return port.error();
    path->gnss.open(std::move(*port), reopener<ByteStream>([o] {
                      return SerialPort::open(o.gnss_device, o.gnss_baud);
                    }),
                    "gnss " + o.gnss_device);
  }
  if (!o.gpsd.empty()) {
    Result<std::unique_ptr<GpsdClient>> client = GpsdClient::open(o.gpsd);
    if (!client.ok()) return client.error();
    path->gpsd = {std::move(*client), "gpsd " + o.gpsd, {}};
  }
  if (!o.can_interface.empty()) {
    Result<std::unique_ptr<SocketCanSource>> can = SocketCanSource::open(o.can_interface);
    if (!can.ok()) {  // socket() fails before the interface is named
      const std::string& m = can.error().message;
      return m.find(o.can_interface) == std::string::npos
                 ? Error{"can " + o.can_interface + ": " + m}
                 : can.error();
    }
    path->can.open(std::move(*can),
                   reopener<CanFrameSource>([o] { return SocketCanSource::open(o.can_interface); }),
                   "can " + o.can_interface);
  } else if (o.can_fd >= 0) {
    Result<std::unique_ptr<CanFrameSource>> can = adopt_can_fd(o.can_fd);
    if (!can.ok()) return can.error();
    // An adopted descriptor cannot be opened again: once it fails it stays closed.
    path->can.open(std::move(*can), nullptr, "can fd " + std::to_string(o.can_fd));
  }
  if (!o.gpio_chip.empty()) {
    GpioConfig gc;
    gc.chip = o.gpio_chip;
    gc.lines = o.gpio_lines;
    Result<std::unique_ptr<GpioInputs>> gpio = GpioInputs::open(gc);
    if (!gpio.ok()) return gpio.error();
    path->gpio.open(std::move(*gpio),
                    reopener<GpioEventSource>([gc] { return GpioInputs::open(gc); }),
                    "gpio " + o.gpio_chip);
  }
  return std::unique_ptr<LivePath>(std::move(path));
}

void FollowLog::add(const Camera& camera, const PoseEstimate& pose) {
  if (!first_camera_enu_) first_camera_enu_ = camera.position_enu;
  last_camera_ = camera;
  last_vehicle_enu_ = pose.display_pos_enu();
}

std::string FollowLog::summary() const {
  if (!first_camera_enu_) return "no fix";
  const glm::dvec2 to_vehicle = last_vehicle_enu_ - glm::dvec2(last_camera_.position_enu);
  const double ahead_m = glm::length(to_vehicle);
  const double cos_off =
      ahead_m > 0.0 ? std::clamp(glm::dot(to_vehicle / ahead_m, last_camera_.forward()), -1.0, 1.0)
                    : 1.0;
  char line[160];
  std::snprintf(line, sizeof line,
                "camera moved %.1f m since the first fix, the vehicle %.1f m ahead and %.1f deg "
                "off its axis",
                glm::length(glm::dvec2(last_camera_.position_enu - *first_camera_enu_)), ahead_m,
                std::acos(cos_off) * 180.0 / std::numbers::pi);
  return line;
}

double FramePacer::next() {
  double now = steady_now_s();
  if (now < due_s_) {
    std::this_thread::sleep_for(std::chrono::duration<double>(due_s_ - now));
    now = steady_now_s();
  }
  // On time (or a little late): keep the schedule. More than a frame late: start again from now.
  due_s_ = now - due_s_ > period_s_ ? now + period_s_ : due_s_ + period_s_;
  return now;
}

}  // namespace berann::nav
