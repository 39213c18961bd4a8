#include "pendant/replay/replay.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <span>
#include <stdexcept>

#include "pendant/control/control_config.hpp"
#include "pendant/controller_switch/controller_switcher.hpp"
#include "pendant/estimation/ekf.hpp"
#include "pendant/estimation/ekf_config.hpp"
#include "pendant/ingest/frames.hpp"
#include "pendant/ingest/ingest_config.hpp"
#include "pendant/ingest/sensor_validator.hpp"
#include "pendant/model/model_config.hpp"
#include "pendant/model/pendulum.hpp"
#include "pendant/model/platform.hpp"

namespace pendant::replay {
namespace {

using Key = std::pair<std::uint64_t, std::uint64_t>;  // (source_timestamp_sample, source_seq)
Key key_of(const msg::SampleHeader& h) {
  return {h.source_timestamp_sample, h.source_seq};
}

// ---- the stages: each mirrors its service's node (services/<name>/<name>_node.cpp) ------------

/// imu_ingest: validate, convert frames, one Measurement per accepted sample.
class IngestStage {
 public:
  explicit IngestStage(const ingest::IngestParams& p) : validator_(p) {}
  std::optional<msg::Measurement> on_attitude(const msg::Attitude& in, std::uint64_t now) {
    ingest::AttitudeSample s;
    s.t_sample_ns = in.header.timestamp_sample;
    s.seq = static_cast<std::uint32_t>(in.header.seq);
    const Eigen::Quaterniond q_fc(in.quaternion_ned_frd[0], in.quaternion_ned_frd[1],
                                  in.quaternion_ned_frd[2], in.quaternion_ned_frd[3]);
    s.q_wb = ingest::attitude_fc_to_model(q_fc);
    s.rate_b =
        ingest::flip_yz({in.angular_rate_frd[0], in.angular_rate_frd[1], in.angular_rate_frd[2]});
    if (validator_.check(s, now) != ingest::Verdict::kAccepted) return std::nullopt;
    msg::Measurement m{};
    m.header = in.header;
    m.orientation_available = true;
    m.angular_rate_available = true;
    m.orientation_timestamp_sample = s.t_sample_ns;
    m.angular_rate_timestamp_sample = s.t_sample_ns;
    m.quaternion_wb = {s.q_wb.w(), s.q_wb.x(), s.q_wb.y(), s.q_wb.z()};
    m.angular_rate_b = {s.rate_b.x(), s.rate_b.y(), s.rate_b.z()};
    return finish(m);
  }
  std::optional<msg::Measurement> on_velocity(const msg::Velocity& in, std::uint64_t now) {
    ingest::VelocitySample s;
    s.t_sample_ns = in.header.timestamp_sample;
    s.seq = static_cast<std::uint32_t>(in.header.seq);
    s.v_w = ingest::flip_yz({in.velocity_ned[0], in.velocity_ned[1], in.velocity_ned[2]});
    if (validator_.check(s, now) != ingest::Verdict::kAccepted) return std::nullopt;
    msg::Measurement m{};
    m.header = in.header;
    m.velocity_available = true;
    m.velocity_timestamp_sample = s.t_sample_ns;
    m.velocity_w = {s.v_w.x(), s.v_w.y(), s.v_w.z()};
    return finish(m);
  }

 private:
  msg::Measurement finish(msg::Measurement& m) {
    m.rejected_count =
        static_cast<std::uint32_t>(validator_.counters(ingest::Sensor::kAttitude).rejected() +
                                   validator_.counters(ingest::Sensor::kVelocity).rejected());
    return m;
  }
  ingest::SensorValidator validator_;
};

/// estimator: the EKF on measurements, holding the latest motor thrusts' achieved wrench.
class EstimatorStage {
 public:
  EstimatorStage(const model::PendulumModel& model, const estimation::EkfParams& p)
      : ekf_(model, p) {}
  void on_thrusts(const msg::MotorThrusts& t) {
    model::Vector6d u;
    for (int i = 0; i < 6; ++i) u(i) = t.achieved_wrench_b[static_cast<std::size_t>(i)];
    if (u.allFinite()) ekf_.hold_input(u);
  }
  std::optional<msg::JointStateEstimate> on_measurement(const msg::Measurement& m,
                                                        std::uint64_t now) {
    using estimation::EkfStatus;
    if (!ekf_.initialized()) {
      if (!m.orientation_available) return std::nullopt;
      epoch_ns_ = m.orientation_timestamp_sample;
      const Eigen::Quaterniond q(m.quaternion_wb[0], m.quaternion_wb[1], m.quaternion_wb[2],
                                 m.quaternion_wb[3]);
      ekf_.initialize_from_orientation(0.0, q);
      return publish(m, now);
    }
    bool advanced = false;
    auto account = [&](EkfStatus s) {
      if (s == EkfStatus::kOk) {
        advanced = true;
      } else if (s == EkfStatus::kTimeJump) {
        ekf_.reset();
      }
    };
    if (m.orientation_available) {
      const Eigen::Quaterniond q(m.quaternion_wb[0], m.quaternion_wb[1], m.quaternion_wb[2],
                                 m.quaternion_wb[3]);
      account(ekf_.update_orientation(t(m.orientation_timestamp_sample), q));
    }
    if (m.velocity_available && ekf_.initialized()) {
      last_velocity_ns_ = now;
      account(ekf_.update_velocity(t(m.velocity_timestamp_sample),
                                   {m.velocity_w[0], m.velocity_w[1], m.velocity_w[2]}));
    }
    if (!m.orientation_available && !m.velocity_available) ++missed_updates_;
    if (advanced) return publish(m, now);
    return std::nullopt;
  }

 private:
  static constexpr std::uint64_t kVelocityMissingNs = 200'000'000;  // estimator_node.cpp
  double t(std::uint64_t ns) const {
    return static_cast<double>(static_cast<std::int64_t>(ns - epoch_ns_)) * 1e-9;
  }
  std::optional<msg::JointStateEstimate> publish(const msg::Measurement& m, std::uint64_t now) {
    if (!ekf_.initialized()) return std::nullopt;
    msg::JointStateEstimate e{};
    e.header = m.header;
    const auto& x = ekf_.state();
    const auto& p = ekf_.covariance();
    for (int i = 0; i < 5; ++i) {
      e.q[static_cast<std::size_t>(i)] = x(i);
      e.qdot[static_cast<std::size_t>(i)] = x(5 + i);
    }
    for (int r = 0; r < 10; ++r)
      for (int c = 0; c < 10; ++c) e.covariance[static_cast<std::size_t>(r * 10 + c)] = p(r, c);
    e.healthy = x.allFinite() && now - last_velocity_ns_ <= kVelocityMissingNs;
    e.diverged = !x.allFinite();
    e.missed_updates = static_cast<std::uint32_t>(missed_updates_);
    e.nis = m.orientation_available ? ekf_.last_orientation_innovation().nis
                                    : ekf_.last_velocity_innovation().nis;
    if (!x.allFinite()) return std::nullopt;
    return e;
  }
  estimation::Ekf ekf_;
  std::uint64_t epoch_ns_ = 0;
  std::uint64_t last_velocity_ns_ = 0;
  std::uint64_t missed_updates_ = 0;
};

/// controller: the switcher's law on every estimate (primary channel, no standby gate).
class ControllerStage {
 public:
  ControllerStage(model::PlatformKind platform, const model::PendulumModel& model,
                  const control::ControlParams& params, const std::string& initial)
      : switcher_(platform, model, params, initial) {}
  void on_switch_request(const msg::ControllerSwitchRequest& r) {
    const std::size_t n = strnlen(r.controller_name.data(), r.controller_name.size());
    switcher_.request(std::string_view(r.controller_name.data(), n));
  }
  std::optional<msg::WrenchCommand> on_estimate(const msg::JointStateEstimate& e) {
    if (e.diverged) return std::nullopt;
    model::Vector10d x;
    for (int i = 0; i < 5; ++i) {
      x(i) = e.q[static_cast<std::size_t>(i)];
      x(5 + i) = e.qdot[static_cast<std::size_t>(i)];
    }
    const model::Vector6d u =
        switcher_.step(x, controller_switch::sample_time_s(e.header.timestamp_sample));
    msg::WrenchCommand cmd{};
    cmd.header = e.header;
    for (int i = 0; i < 6; ++i) cmd.wrench_b[static_cast<std::size_t>(i)] = u(i);
    const auto name = switcher_.active_name();
    cmd.controller = name == "lqr"      ? msg::ControllerKind::CONTROLLER_LQR
                     : name == "pdplus" ? msg::ControllerKind::CONTROLLER_PDPLUS
                                        : msg::ControllerKind::CONTROLLER_NONE;
    return cmd;
  }

 private:
  controller_switch::ControllerSwitcher switcher_;
};

// ---- comparison -------------------------------------------------------------------------------

struct Compare {
  StageComparison& c;
  bool all_equal = true;
  std::string first;
  void value(const char* field, double a, double b) {
    if (std::memcmp(&a, &b, sizeof a) != 0) {
      if (all_equal && first.empty())
        first = std::string(field) + " " + std::to_string(a) + " != " + std::to_string(b);
      all_equal = false;
    }
    if (std::isfinite(a) && std::isfinite(b))
      c.max_abs_diff = std::max(c.max_abs_diff, std::abs(a - b));
  }
  template <std::size_t N>
  void values(const char* field, const std::array<double, N>& a, const std::array<double, N>& b) {
    for (std::size_t i = 0; i < N; ++i) value(field, a[i], b[i]);
  }
  void flag(const char* field, std::uint64_t a, std::uint64_t b) {
    if (a != b) {
      if (all_equal && first.empty())
        first = std::string(field) + " " + std::to_string(a) + " != " + std::to_string(b);
      all_equal = false;
    }
  }
  void done(std::uint64_t seq) {
    ++c.matched;
    if (all_equal) {
      ++c.exact;
    } else if (c.first_difference.empty()) {
      c.first_difference = "source_seq " + std::to_string(seq) + ": " + first;
    }
  }
};

void compare(StageComparison& c, const msg::Measurement& a, const msg::Measurement& b) {
  Compare k{c, true, {}};
  k.flag("orientation_available", a.orientation_available, b.orientation_available);
  k.flag("velocity_available", a.velocity_available, b.velocity_available);
  k.flag("orientation_timestamp_sample", a.orientation_timestamp_sample,
         b.orientation_timestamp_sample);
  k.flag("velocity_timestamp_sample", a.velocity_timestamp_sample, b.velocity_timestamp_sample);
  // rejected_count is not compared: it counts verdicts on samples imu_ingest rejected, whose `now`
  // (its receive time) the recording does not have (README.md, "Two passes").
  k.values("quaternion_wb", a.quaternion_wb, b.quaternion_wb);
  k.values("angular_rate_b", a.angular_rate_b, b.angular_rate_b);
  k.values("velocity_w", a.velocity_w, b.velocity_w);
  k.done(a.header.source_seq);
}

void compare(StageComparison& c, const msg::JointStateEstimate& a,
             const msg::JointStateEstimate& b) {
  Compare k{c, true, {}};
  k.values("q", a.q, b.q);
  k.values("qdot", a.qdot, b.qdot);
  k.values("covariance", a.covariance, b.covariance);
  k.value("nis", a.nis, b.nis);
  k.flag("diverged", a.diverged, b.diverged);
  k.flag("missed_updates", a.missed_updates, b.missed_updates);
  k.done(a.header.source_seq);
}

void compare(StageComparison& c, const msg::WrenchCommand& a, const msg::WrenchCommand& b) {
  Compare k{c, true, {}};
  k.values("wrench_b", a.wrench_b, b.wrench_b);
  k.flag("controller", static_cast<std::uint64_t>(a.controller),
         static_cast<std::uint64_t>(b.controller));
  k.done(a.header.source_seq);
}

bool equal(const msg::JointStateEstimate& a, const msg::JointStateEstimate& b) {
  StageComparison scratch;
  compare(scratch, a, b);
  return scratch.exact == 1;
}

template <typename T>
std::map<Key, const T*> index(const std::vector<Stamped<T>>& v) {
  std::map<Key, const T*> m;
  for (const auto& s : v) m.emplace(key_of(s.msg.header), &s.msg);  // first of a key wins
  return m;
}

/// The merged event stream of a pass, in receive order (stable: ties keep the listed order).
struct Event {
  std::uint64_t t;
  int kind;
  std::size_t i;
};
enum Kind { kSwitch, kThrusts, kAttitude, kVelocity, kMeasurement, kEstimate };

/// Events are ordered by the samples' publish times (header.timestamp, the publishers' clock, which
/// is the host's): the order a service received them in, up to transport delays of microseconds.
/// The recorder's receive times are not used for ordering: a recorder that fell behind takes a
/// burst of several topics at once and stamps them in its own reader order.
template <typename T>
void add(std::vector<Event>& ev, const std::vector<Stamped<T>>& v, int kind) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::uint64_t t = v[i].msg.header.timestamp;
    ev.push_back({t != 0 ? t : v[i].log_time, kind, i});
  }
}

std::string kind_name(msg::ControllerKind k) {
  return k == msg::ControllerKind::CONTROLLER_PDPLUS ? "pdplus" : "lqr";
}

}  // namespace

Result run(const RecordedRun& rec, const config::ConfigNode& root, const Options& options) {
  Result r;
  const model::PendulumModel model(model::load_pendulum_params(root.child("model")));
  const auto ingest_params = ingest::load_ingest_params(root.child("ingest"));
  const auto ekf_params = estimation::load_ekf_params(root.child("estimator"));
  const auto control_params = control::load_control_params(root.child("control"));

  // Platform and initial law: as the recording's commands say unless told otherwise.
  std::string platform = options.platform;
  if (platform.empty() && !rec.wrench.empty()) {
    const auto p = rec.wrench.front().msg.platform;
    platform = p == msg::PlatformKind::PLATFORM_OD   ? "od"
               : p == msg::PlatformKind::PLATFORM_MA ? "ma"
                                                     : "pt";
  }
  if (platform.empty())
    platform = root.has("platform") ? root.require<std::string>("platform") : "pt";
  const auto kind = model::parse_platform(platform);
  if (!kind)
    throw std::invalid_argument("replay: platform '" + platform + "': expected od, pt or ma");
  std::string controller = options.controller;
  if (controller.empty())
    controller = rec.wrench.empty() ? "lqr" : kind_name(rec.wrench.front().msg.controller);
  r.platform = platform;
  r.controller_name = controller;

  const auto rec_meas = index(rec.measurement);
  const auto rec_est = index(rec.estimate);
  const auto rec_wrench = index(rec.wrench);
  r.ingest.recorded = rec.measurement.size();
  r.estimator.recorded = r.chained_estimate.recorded = rec.estimate.size();
  r.controller.recorded = r.chained_wrench.recorded = rec.wrench.size();

  // imu_ingest's `now` for a sensor sample: the publish time of the measurement it made of it (its
  // clock microseconds after the check), else the recorder's receive time.
  std::map<Key, std::uint64_t> ingest_now;
  for (const auto& s : rec.measurement)
    ingest_now.emplace(key_of(s.msg.header), s.msg.header.timestamp);
  auto now_of = [&](const msg::SampleHeader& h, std::uint64_t log_time) {
    const auto it = ingest_now.find(key_of(h));
    return it != ingest_now.end() ? it->second : log_time;
  };
  // Per stage: ingest on the sensor samples, in publish order.
  {
    IngestStage ingest(ingest_params);
    std::vector<Event> ev;
    add(ev, rec.attitude, kAttitude);
    add(ev, rec.velocity, kVelocity);
    std::stable_sort(ev.begin(), ev.end(),
                     [](const Event& a, const Event& b) { return a.t < b.t; });
    for (const auto& e : ev) {
      const auto& sh =
          e.kind == kAttitude ? rec.attitude[e.i].msg.header : rec.velocity[e.i].msg.header;
      const std::uint64_t lt =
          e.kind == kAttitude ? rec.attitude[e.i].log_time : rec.velocity[e.i].log_time;
      const auto m = e.kind == kAttitude
                         ? ingest.on_attitude(rec.attitude[e.i].msg, now_of(sh, lt))
                         : ingest.on_velocity(rec.velocity[e.i].msg, now_of(sh, lt));
      if (!m) continue;
      ++r.ingest.replayed;
      if (auto it = rec_meas.find(key_of(m->header)); it != rec_meas.end())
        compare(r.ingest, *m, *it->second);
    }
  }
  // The motor thrusts in publish order. The estimator holds the latest thrust sample it has taken
  // when it processes a measurement; which one that was depends on where its wake-ups fell (all
  // pending thrusts are taken before the pending measurements), which is not recorded. Default: the
  // last one published before the measurement. Where that does not reproduce the recorded
  // estimate, the other thrust samples it could have held (published after the one held before and
  // before the recorded estimate was published) are tried; the choice is kept for the chained pass.
  std::vector<const msg::MotorThrusts*> thrusts;
  for (const auto& t : rec.thrusts) thrusts.push_back(&t.msg);
  std::stable_sort(thrusts.begin(), thrusts.end(), [](const auto* x, const auto* y) {
    return x->header.timestamp < y->header.timestamp;
  });
  auto published_by = [&](std::uint64_t t, std::size_t from) {
    while (from < thrusts.size() && thrusts[from]->header.timestamp <= t) ++from;
    return from;
  };
  std::map<Key, std::size_t> held_count;  // measurement -> thrust samples taken before it
  {
    std::vector<const msg::Measurement*> ms;
    for (const auto& m : rec.measurement) ms.push_back(&m.msg);
    std::stable_sort(ms.begin(), ms.end(), [](const auto* x, const auto* y) {
      return x->header.timestamp < y->header.timestamp;
    });
    std::optional<EstimatorStage> est;
    est.emplace(model, ekf_params);
    std::size_t taken = 0;
    auto attempt = [&](std::size_t count, const msg::Measurement& m) {
      std::pair<EstimatorStage, std::optional<msg::JointStateEstimate>> out{*est, std::nullopt};
      if (count > taken) out.first.on_thrusts(*thrusts[count - 1]);
      out.second = out.first.on_measurement(m, m.header.timestamp);
      return out;
    };
    for (const auto* m : ms) {
      // A measurement the live estimator made no estimate of was lost to it (its reader's history
      // overflowed while it was late) or did not advance the filter; feeding it would change the
      // filter where the live one did not change: only measurements with a recorded estimate.
      if (rec_est.find(key_of(m->header)) == rec_est.end()) {
        ++r.estimator_skipped;
        continue;
      }
      const std::size_t c0 = published_by(m->header.timestamp, taken);
      auto best = attempt(c0, *m);
      std::size_t chosen = c0;
      const auto twin = rec_est.find(key_of(m->header));
      if (twin != rec_est.end() && !(best.second && equal(*best.second, *twin->second))) {
        const std::size_t c_max = published_by(twin->second->header.timestamp, taken);
        for (std::size_t c = c_max + 1; c-- > taken;) {
          if (c == c0) continue;
          auto trial = attempt(c, *m);
          if (trial.second && equal(*trial.second, *twin->second)) {
            best = std::move(trial);
            chosen = c;
            ++r.estimator_reordered;
            break;
          }
        }
      }
      est.emplace(std::move(best.first));
      taken = std::max(taken, chosen);
      held_count[key_of(m->header)] = chosen;
      if (!best.second) continue;
      ++r.estimator.replayed;
      if (twin != rec_est.end()) compare(r.estimator, *best.second, *twin->second);
    }
  }
  // Per stage: controller on the recorded estimates and switch requests.
  {
    ControllerStage ctl(*kind, model, control_params, controller);
    std::vector<Event> ev;
    add(ev, rec.switch_requests, kSwitch);
    add(ev, rec.estimate, kEstimate);
    std::stable_sort(ev.begin(), ev.end(),
                     [](const Event& a, const Event& b) { return a.t < b.t; });
    for (const auto& e : ev) {
      if (e.kind == kSwitch) {
        ctl.on_switch_request(rec.switch_requests[e.i].msg);
        continue;
      }
      const auto out = ctl.on_estimate(rec.estimate[e.i].msg);
      if (!out) continue;
      ++r.controller.replayed;
      if (auto it = rec_wrench.find(key_of(out->header)); it != rec_wrench.end())
        compare(r.controller, *out, *it->second);
    }
  }
  // Chained: sensor samples -> ingest -> estimator -> controller; recorded thrusts and switches.
  {
    IngestStage ingest(ingest_params);
    EstimatorStage est(model, ekf_params);
    ControllerStage ctl(*kind, model, control_params, controller);
    std::vector<Event> ev;
    add(ev, rec.switch_requests, kSwitch);
    add(ev, rec.attitude, kAttitude);
    add(ev, rec.velocity, kVelocity);
    std::stable_sort(ev.begin(), ev.end(),
                     [](const Event& a, const Event& b) { return a.t < b.t; });
    // A measurement reaches the estimator when the recorded one was published (its place among the
    // thrusts); without a recorded twin, when its sensor sample was.
    std::map<Key, std::uint64_t> meas_time;
    for (const auto& s : rec.measurement)
      meas_time.emplace(key_of(s.msg.header), s.msg.header.timestamp);
    std::vector<std::pair<std::uint64_t, msg::Measurement>> pending;
    std::uint64_t t0 = 0;
    std::array<double, 5> sq{};
    std::array<double, 6> sw{};
    std::size_t taken = 0;
    auto deliver = [&](const msg::Measurement& m, std::uint64_t t) {
      const auto h = held_count.find(key_of(m.header));
      const std::size_t count = h != held_count.end() ? h->second : published_by(t, taken);
      if (count > taken) {
        est.on_thrusts(*thrusts[count - 1]);
        taken = count;
      }
      const auto e = est.on_measurement(m, t);
      if (!e) return;
      ++r.chained_estimate.replayed;
      const auto it = rec_est.find(key_of(e->header));
      if (it != rec_est.end()) compare(r.chained_estimate, *e, *it->second);
      const auto w = ctl.on_estimate(*e);
      if (w) ++r.chained_wrench.replayed;
      const auto wt = w ? rec_wrench.find(key_of(w->header)) : rec_wrench.end();
      if (wt != rec_wrench.end()) compare(r.chained_wrench, *w, *wt->second);
      if (it == rec_est.end()) return;
      if (t0 == 0) t0 = e->header.timestamp_sample;
      ChainedPoint p{};
      p.t_s =
          static_cast<double>(static_cast<std::int64_t>(e->header.timestamp_sample - t0)) * 1e-9;
      p.q_recorded = it->second->q;
      p.q_replayed = e->q;
      for (std::size_t i = 0; i < 5; ++i) {
        const double d = e->q[i] - it->second->q[i];
        r.max_abs_dq[i] = std::max(r.max_abs_dq[i], std::abs(d));
        sq[i] += d * d;
      }
      p.has_wrench = wt != rec_wrench.end();
      if (p.has_wrench) {
        p.wrench_recorded = wt->second->wrench_b;
        p.wrench_replayed = w->wrench_b;
        for (std::size_t i = 0; i < 6; ++i) {
          const double d = w->wrench_b[i] - wt->second->wrench_b[i];
          r.max_abs_dwrench[i] = std::max(r.max_abs_dwrench[i], std::abs(d));
          sw[i] += d * d;
        }
      }
      r.points.push_back(p);
    };
    auto flush_until = [&](std::uint64_t t) {
      std::size_t k = 0;
      for (; k < pending.size() && pending[k].first <= t; ++k)
        deliver(pending[k].second, pending[k].first);
      pending.erase(pending.begin(), pending.begin() + static_cast<long>(k));
    };
    for (const auto& e : ev) {
      flush_until(e.t);
      if (e.kind == kSwitch) {
        ctl.on_switch_request(rec.switch_requests[e.i].msg);
      } else {
        const auto& sh =
            e.kind == kAttitude ? rec.attitude[e.i].msg.header : rec.velocity[e.i].msg.header;
        const std::uint64_t lt =
            e.kind == kAttitude ? rec.attitude[e.i].log_time : rec.velocity[e.i].log_time;
        const auto m = e.kind == kAttitude
                           ? ingest.on_attitude(rec.attitude[e.i].msg, now_of(sh, lt))
                           : ingest.on_velocity(rec.velocity[e.i].msg, now_of(sh, lt));
        if (!m) continue;
        const auto it = meas_time.find(key_of(m->header));
        const std::uint64_t at = it != meas_time.end() ? std::max(it->second, e.t) : e.t;
        auto pos = std::upper_bound(pending.begin(), pending.end(), at,
                                    [](std::uint64_t v, const auto& p) { return v < p.first; });
        pending.insert(pos, {at, *m});
      }
    }
    flush_until(UINT64_MAX);
    const double n = static_cast<double>(std::max<std::size_t>(r.points.size(), 1));
    std::size_t nw = 0;
    for (const auto& p : r.points) nw += p.has_wrench ? 1 : 0;
    for (std::size_t i = 0; i < 5; ++i) r.rms_dq[i] = std::sqrt(sq[i] / n);
    for (std::size_t i = 0; i < 6; ++i)
      r.rms_dwrench[i] = std::sqrt(sw[i] / static_cast<double>(std::max<std::size_t>(nw, 1)));
  }
  return r;
}

}  // namespace pendant::replay
