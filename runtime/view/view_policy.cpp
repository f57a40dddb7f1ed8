#include <berann/view/view_policy.hpp>

#include <algorithm>
#include <cmath>

#include <berann/core/file_io.hpp>
#include <berann/core/json_reader.hpp>

namespace berann {
namespace {

constexpr JsonName<ViewMode> kModes[] = {
    {"auto", ViewMode::automatic},
    {"degressive", ViewMode::degressive},
    {"progressive", ViewMode::progressive},
};

// The spring's substep: 30 and 60 fps cut a span into the same substeps.
constexpr double kSubstepsPerS = 240.0;
constexpr double kMaxSubsteps = 2400.0;

std::string num(double v) {
  return JsonReader::number_text(v);
}

Degrees angle(const JsonValue& v) {
  return Degrees(v.number(0.0, 90.0));
}

double positive(const JsonValue& v) {
  const double x = v.number();
  if (v.present() && !v.failed() && x <= 0.0) v.fail("must be > 0, found " + num(x));
  return x;
}

// 0 at or below 0, 1 at or above 1, eased (zero slope at both ends) between.
double smoothstep(double x) {
  const double t = std::clamp(x, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

Degrees clamp_angle(Degrees a) {
  return Degrees(std::isnan(a.value) ? 0.0 : std::clamp(a.value, 0.0, 90.0));
}

}  // namespace

const char* to_string(ViewMode mode) {
  switch (mode) {
    case ViewMode::automatic:
      return "auto";
    case ViewMode::degressive:
      return "degressive";
    case ViewMode::progressive:
      return "progressive";
  }
  return "?";
}

Result<ViewAnglePolicyConfig> parse_view_policy(const std::string& json_text,
                                                const std::string& source) {
  JsonReader r(source);
  const nlohmann::json doc = r.parse(json_text);
  if (r.failed()) return r.error();
  const JsonValue root = r.root(doc);
  if (!root.object()) return r.error();
  ViewAnglePolicyConfig p;
  p.name = root["name"].optional_string();
  (void)root["description"].optional_string();
  if (const JsonValue mode = root["initial_mode"]; mode.present()) {
    p.initial_mode = mode.enumeration(kModes).value_or(p.initial_mode);
  }
  const JsonValue a = root["auto"];
  if (a.object()) {
    AutoViewAngles& at = p.automatic;
    at.open_road = angle(a["open_road_deg"]);
    at.slow = angle(a["slow_deg"]);
    at.slow_speed_mps = a["slow_speed_mps"].number(0.0);
    at.open_road_speed_mps = a["open_road_speed_mps"].number(0.0);
    at.turn = angle(a["turn_deg"]);
    at.turn_near_m = a["turn_near_m"].number(0.0);
    at.turn_far_m = a["turn_far_m"].number(0.0);
    at.turn_hold_s = a["turn_hold_s"].number(0.0);
    if (!r.failed() && at.open_road_speed_mps <= at.slow_speed_mps) {
      a["open_road_speed_mps"].fail("must be greater than slow_speed_mps (" +
                                    num(at.open_road_speed_mps) + " <= " + num(at.slow_speed_mps) +
                                    ")");
    }
    if (!r.failed() && at.turn_far_m <= at.turn_near_m) {
      a["turn_far_m"].fail("must be greater than turn_near_m (" + num(at.turn_far_m) +
                           " <= " + num(at.turn_near_m) + ")");
    }
  }
  p.degressive = angle(root["degressive_deg"]);
  p.progressive = angle(root["progressive_deg"]);
  p.max_rate_deg_s = positive(root["max_rate_deg_s"]);
  p.ease_s = root["ease_s"].number(0.0);
  if (r.failed()) return r.error();
  return p;
}

Result<ViewAnglePolicyConfig> load_view_policy(const std::string& path) {
  auto text = read_text_file(path);
  if (!text) return text.error();
  return parse_view_policy(*text, path);
}

PolicyInput policy_input(const PoseEstimate& pose) {
  PolicyInput in;
  in.speed_mps = pose.speed_mps;
  in.has_next_turn = pose.route.matched && pose.route.has_next_turn;
  in.next_turn_m = pose.route.next_turn_m;
  in.view_presses = pose.view_presses;
  return in;
}

ViewAnglePolicy::ViewAnglePolicy(const ViewAnglePolicyConfig& policy)
    : policy_(policy), mode_(policy.initial_mode) {
  BERANN_CHECK(policy.max_rate_deg_s > 0.0, "view policy: max_rate_deg_s must be > 0");
  BERANN_CHECK(policy.ease_s >= 0.0, "view policy: ease_s must be >= 0");
  BERANN_CHECK(policy.automatic.slow_speed_mps < policy.automatic.open_road_speed_mps,
               "view policy: slow_speed_mps must be below open_road_speed_mps");
  BERANN_CHECK(policy.automatic.turn_near_m < policy.automatic.turn_far_m,
               "view policy: turn_near_m must be below turn_far_m");
}

void ViewAnglePolicy::set_fixed(Degrees alpha) {
  set_sweep(alpha, alpha, 0.0, 0.0);
}

void ViewAnglePolicy::set_sweep(Degrees from, Degrees to, double start_s, double duration_s) {
  override_ = Override{clamp_angle(from), clamp_angle(to), start_s, duration_s};
}

Degrees ViewAnglePolicy::auto_target(const PolicyInput& in, double t_s) {
  const AutoViewAngles& a = policy_.automatic;
  if (!std::isfinite(in.speed_mps)) return target_;
  const double s = smoothstep((std::abs(in.speed_mps) - a.slow_speed_mps) /
                              (a.open_road_speed_mps - a.slow_speed_mps));
  const Degrees by_speed = a.slow + (a.open_road - a.slow) * s;
  double w = 0.0;
  if (in.has_next_turn && std::isfinite(in.next_turn_m)) {
    const double d = std::max(in.next_turn_m, 0.0);
    w = smoothstep((a.turn_far_m - d) / (a.turn_far_m - a.turn_near_m));
  }
  // A rising weight is taken at once (alpha eases anyway); a falling one after the hold.
  if (w >= turn_weight_ || t_s >= turn_hold_until_s_) {
    turn_weight_ = w;
    turn_hold_until_s_ = t_s + a.turn_hold_s;
  }
  return by_speed + (a.turn - by_speed) * turn_weight_;
}

void ViewAnglePolicy::follow(double dt) {
  if (dt <= 0.0) return;
  const double cap = policy_.max_rate_deg_s;
  const double n = std::clamp(std::ceil(dt * kSubstepsPerS - 1e-9), 1.0, kMaxSubsteps);
  const double h = dt / n;
  for (int i = 0; i < static_cast<int>(n); ++i) {
    const double x = alpha_.value - target_.value;
    const double v = rate_deg_s_;
    double x1 = 0.0, v1 = 0.0;
    if (policy_.ease_s > 0.0) {
      // Critically damped: x(t) = (x + (v + w x) t) e^-wt, exact over the substep.
      const double w = 1.0 / policy_.ease_s;
      const double e = std::exp(-w * h);
      x1 = (x + (v + w * x) * h) * e;
      v1 = (v - w * (v + w * x) * h) * e;
    } else {
      x1 = x - std::clamp(x, -cap * h, cap * h);
      v1 = (x1 - x) / h;
    }
    alpha_ = alpha_ + Degrees(std::clamp(x1 - x, -cap * h, cap * h));
    rate_deg_s_ = std::clamp(v1, -cap, cap);
  }
}

PolicyOutput ViewAnglePolicy::update(const PolicyInput& in, double t_s) {
  if (!std::isfinite(t_s)) return {alpha_, mode_, overridden()};
  // Alpha follows the target it had: a new target takes effect from this sample's time on,
  // so a change is followed the same way at any frame rate.
  if (started_ && !override_) follow(t_s - t_s_);
  if (started_ && in.view_presses > presses_) {
    const std::uint32_t steps = (in.view_presses - presses_) % 3;
    mode_ = static_cast<ViewMode>((static_cast<unsigned>(mode_) + steps) % 3);
  }
  presses_ = in.view_presses;  // a counter that went down (a reset) is taken as it is

  const Degrees automatic = auto_target(in, t_s);
  switch (mode_) {
    case ViewMode::automatic:
      target_ = automatic;
      break;
    case ViewMode::degressive:
      target_ = policy_.degressive;
      break;
    case ViewMode::progressive:
      target_ = policy_.progressive;
      break;
  }
  target_ = clamp_angle(target_);

  if (override_) {
    const Override& o = *override_;
    const double u =
        o.duration_s > 0.0 ? std::clamp((t_s - o.start_s) / o.duration_s, 0.0, 1.0) : 1.0;
    alpha_ = o.from + (o.to - o.from) * u;
    rate_deg_s_ = 0.0;
  } else if (!started_) {
    alpha_ = target_;
    rate_deg_s_ = 0.0;
  }
  started_ = true;
  t_s_ = t_s;
  return {alpha_, mode_, overridden()};
}

}  // namespace berann
