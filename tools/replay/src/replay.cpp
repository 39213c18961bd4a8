#include "pendant/replay/replay.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <span>
#include <stdexcept>

#include "pendant/control/control_config.hpp"
#include "pendant/controller_switch/controller_switcher.hpp"
#include "pendant/estimation/ekf.hpp"
#include "pendant/estimation/ekf_config.hpp"
#include "pendant/estimation/estimator_wire.hpp"
#include "pendant/ingest/ingest_config.hpp"
#include "pendant/ingest/measurement_wire.hpp"
#include "pendant/model/model_config.hpp"
#include "pendant/model/pendulum.hpp"
#include "pendant/model/platform.hpp"

namespace pendant::replay {
namespace {

using Key = std::pair<std::uint64_t, std::uint64_t>;  // (source_timestamp_sample, source_seq)
Key key_of(const msg::SampleHeader& h) {
  return {h.source_timestamp_sample, h.source_seq};
}

// ---- the stages: the step each service runs on a sample (core/ingest, core/estimation) ---------

/// imu_ingest: core/ingest's measure(), the step the imu_ingest service runs.
class IngestStage {
 public:
  explicit IngestStage(const ingest::IngestParams& p) : validator_(p) {}
  std::optional<msg::Measurement> on_attitude(const msg::Attitude& in, std::uint64_t now) {
    return finish(ingest::measure(validator_, in, now));
  }
  std::optional<msg::Measurement> on_velocity(const msg::Velocity& in, std::uint64_t now) {
    return finish(ingest::measure(validator_, in, now));
  }

 private:
  std::optional<msg::Measurement> finish(std::optional<msg::Measurement> m) {
    if (m) m->rejected_count = ingest::rejected_count(validator_);
    return m;
  }
  ingest::SensorValidator validator_;
};

/// estimator: core/estimation's EstimatorCore, the object the estimator service runs.
class EstimatorStage {
 public:
  EstimatorStage(const model::PendulumModel& model, const estimation::EkfParams& p)
      : core_(model, p) {}
  void on_thrusts(const msg::MotorThrusts& t) {
    core_.on_input(t.header.timestamp, estimation::achieved_wrench(t));
  }
  /// The estimate due (header: the measurement's, as the service derives it), if any.
  std::optional<msg::JointStateEstimate> on_measurement(const msg::Measurement& m,
                                                        std::uint64_t now) {
    if (!core_.on_measurement(estimation::from_wire(m), now)) return std::nullopt;
    msg::JointStateEstimate e{};
    e.header = m.header;
    estimation::to_wire(core_.estimate(), &e);
    return e;
  }
  bool initialized() const { return core_.ekf().initialized(); }
  bool seed(std::uint64_t t_ns, const msg::JointStateEstimate& e) {
    return core_.seed(t_ns, estimation::from_wire(e)) == estimation::EkfStatus::kOk;
  }

 private:
  estimation::EstimatorCore core_;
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
  // healthy is not compared: it depends on the estimator's receive times (`now`), not recorded.
  k.flag("input_timestamp", a.input_timestamp, b.input_timestamp);
  k.flag("velocity_count", a.velocity_count, b.velocity_count);
  for (std::size_t i = 0; i < a.velocity_timestamp_sample.size(); ++i) {
    k.flag("velocity_timestamp_sample", a.velocity_timestamp_sample[i],
           b.velocity_timestamp_sample[i]);
    k.flag("velocity_input_timestamp", a.velocity_input_timestamp[i],
           b.velocity_input_timestamp[i]);
  }
  k.flag("updates", a.updates, b.updates);
  k.done(a.header.source_seq);
}

void compare(StageComparison& c, const msg::WrenchCommand& a, const msg::WrenchCommand& b) {
  Compare k{c, true, {}};
  k.values("wrench_b", a.wrench_b, b.wrench_b);
  k.flag("controller", static_cast<std::uint64_t>(a.controller),
         static_cast<std::uint64_t>(b.controller));
  k.done(a.header.source_seq);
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

/// Sorts a pass's events by time; ties keep the order they were added in.
void in_order(std::vector<Event>& ev) {
  std::stable_sort(ev.begin(), ev.end(), [](const Event& a, const Event& b) { return a.t < b.t; });
}

/// The recorded sensor samples in publish order (attitude before velocity on a tie): what
/// imu_ingest received.
std::vector<Event> sensor_events(const RecordedRun& rec) {
  std::vector<Event> ev;
  add(ev, rec.attitude, kAttitude);
  add(ev, rec.velocity, kVelocity);
  in_order(ev);
  return ev;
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

  const auto rec_est = index(rec.estimate);
  const auto rec_wrench = index(rec.wrench);
  r.ingest.recorded = rec.measurement.size();
  r.estimator.recorded = r.chained_estimate.recorded = rec.estimate.size();
  r.controller.recorded = r.chained_wrench.recorded = rec.wrench.size();

  // imu_ingest's `now` for a sensor sample: the publish time of the measurement it made of it (its
  // clock microseconds after the check), else the recorder's receive time.
  // An attitude and a velocity sample may share (sample time, seq): both sensors' first samples
  // at one tick. Here a measurement is told apart by its sensor too.
  using SensorKey = std::pair<Key, bool>;  // (key, orientation_available)
  std::map<SensorKey, std::uint64_t> ingest_now;
  std::map<SensorKey, const msg::Measurement*> rec_meas_by_sensor;
  for (const auto& s : rec.measurement) {
    const SensorKey k{key_of(s.msg.header), static_cast<bool>(s.msg.orientation_available)};
    ingest_now.emplace(k, s.msg.header.timestamp);
    rec_meas_by_sensor.emplace(k, &s.msg);
  }
  // Recorded measurements whose sensor sample the recording lacks (see StageComparison).
  {
    std::set<SensorKey> sensor_keys;
    std::uint64_t first_att = UINT64_MAX, first_vel = UINT64_MAX;
    for (const auto& s : rec.attitude) {
      sensor_keys.emplace(key_of(s.msg.header), true);
      first_att = std::min(first_att, s.msg.header.source_timestamp_sample);
    }
    for (const auto& s : rec.velocity) {
      sensor_keys.emplace(key_of(s.msg.header), false);
      first_vel = std::min(first_vel, s.msg.header.source_timestamp_sample);
    }
    for (const auto& [k, m] : rec_meas_by_sensor) {
      if (sensor_keys.count(k) != 0) continue;
      ++r.ingest.without_inputs;
      if (k.first.first < (k.second ? first_att : first_vel)) ++r.ingest.without_inputs_at_start;
    }
  }
  auto now_of = [&](const msg::SampleHeader& h, std::uint64_t log_time, bool attitude) {
    const auto it = ingest_now.find(SensorKey{key_of(h), attitude});
    return it != ingest_now.end() ? it->second : log_time;
  };
  // One sensor sample (an attitude or velocity event) through an ingest stage, both passes alike.
  auto ingest_one = [&](IngestStage& ingest, const Event& e) {
    const bool att = e.kind == kAttitude;
    const auto& sh = att ? rec.attitude[e.i].msg.header : rec.velocity[e.i].msg.header;
    const std::uint64_t lt = att ? rec.attitude[e.i].log_time : rec.velocity[e.i].log_time;
    return att ? ingest.on_attitude(rec.attitude[e.i].msg, now_of(sh, lt, true))
               : ingest.on_velocity(rec.velocity[e.i].msg, now_of(sh, lt, false));
  };
  // Per stage: ingest on the sensor samples, in publish order.
  {
    IngestStage ingest(ingest_params);
    for (const auto& e : sensor_events(rec)) {
      const auto m = ingest_one(ingest, e);
      if (!m) continue;
      ++r.ingest.replayed;
      const SensorKey k{key_of(m->header), static_cast<bool>(m->orientation_available)};
      if (auto it = rec_meas_by_sensor.find(k); it != rec_meas_by_sensor.end())
        compare(r.ingest, *m, *it->second);
    }
  }
  // The estimator's schedule, from what each recorded estimate names (estimate.idl): the velocity
  // measurements reached since the previous estimate with the thrusts sample held at each, then the
  // orientation measurement with the thrusts held at it, in the order the estimator took them.
  // Measurements without a place in it were lost to the live estimator (its reader history). An
  // update the estimates do not name shows in their update counts (`estimator_unnamed`).
  std::map<std::uint64_t, const msg::MotorThrusts*> thrust_at;  // by publish time
  for (const auto& t : rec.thrusts) thrust_at.emplace(t.msg.header.timestamp, &t.msg);
  std::map<std::uint64_t, const msg::Measurement*> velocity_at;  // by velocity sample time
  for (const auto& m : rec.measurement)
    if (m.msg.velocity_available) velocity_at.emplace(m.msg.velocity_timestamp_sample, &m.msg);
  std::vector<const msg::JointStateEstimate*> estimates;  // in the estimator's publish order
  for (const auto& e : rec.estimate) estimates.push_back(&e.msg);
  std::stable_sort(estimates.begin(), estimates.end(),
                   [](const auto* x, const auto* y) { return x->header.seq < y->header.seq; });
  struct Step {
    Key key;                              ///< the measurement's
    std::uint64_t input_ns;               ///< thrusts sample held (publish time), 0: none
    std::uint64_t at;                     ///< the recorded measurement's publish time
    const msg::JointStateEstimate* twin;  ///< the estimate it yielded (orientation steps)
    bool unnamed;                         ///< updates before it that no estimate names
  };
  std::vector<Step> steps;
  const msg::JointStateEstimate* seeded = nullptr;
  {
    const msg::JointStateEstimate* prev = nullptr;
    bool started = false;
    for (const auto* e : estimates) {
      if (prev && e->header.seq == prev->header.seq) continue;  // a duplicate in the recording
      const auto mq = rec_meas_by_sensor.find(SensorKey{key_of(e->header), true});
      // The first estimate of a recorded measurement starts the replay: from its sample when it
      // was the filter's first, else (the recording began after the estimator did, or lost the
      // first measurements) from the estimate itself.
      if (!started && mq != rec_meas_by_sensor.end()) {
        started = true;
        if (e->updates > 1) seeded = e;
      }
      if (mq == rec_meas_by_sensor.end()) {
        // Its measurement is not recorded (before the start: nothing is lost). The next estimate's
        // update count shows the gap (the per-stage pass below counts it).
        prev = e;
        continue;
      }
      const msg::Measurement& q = *mq->second;
      // The velocity samples it names, in the order the estimator reached them (the one inside
      // the orientation's own measurement left to it). More than it names, or one the recording
      // lost, leave a gap (counted below by the update counts).
      const std::size_t named =
          std::min<std::size_t>(e->velocity_count, e->velocity_timestamp_sample.size());
      bool gap = e->velocity_count > named;
      for (std::size_t i = 0; prev && i < named; ++i) {
        const auto mv = velocity_at.find(e->velocity_timestamp_sample[i]);
        if (mv == velocity_at.end()) {
          gap = true;
          continue;
        }
        if (mv->second == &q) continue;
        steps.push_back({key_of(mv->second->header), e->velocity_input_timestamp[i],
                         mv->second->header.timestamp, nullptr, false});
      }
      steps.push_back(
          {mq->first.first, e->input_timestamp, q.header.timestamp, e, gap && prev && e != seeded});
      prev = e;
    }
  }
  // Per stage: the estimator on the schedule's recorded measurements and thrusts.
  auto hold = [&](EstimatorStage& est, std::uint64_t input_ns, std::uint64_t* missing) {
    if (input_ns == 0) return;
    if (const auto t = thrust_at.find(input_ns); t != thrust_at.end()) {
      est.on_thrusts(*t->second);
    } else if (missing) {
      ++*missing;  // not recorded: the previous one stays held
    }
  };
  {
    EstimatorStage est(model, ekf_params);
    bool after_unnamed = false;
    const msg::JointStateEstimate* prev_twin = nullptr;
    std::uint64_t prev_updates = 0;
    for (const auto& st : steps) {
      // Orientation steps yield an estimate (twin), velocity steps none.
      const msg::Measurement& m = *rec_meas_by_sensor.at(SensorKey{st.key, st.twin != nullptr});
      if (st.twin == seeded && seeded && !est.initialized()) {
        // Start from the first recorded estimate (its state, covariance, sample time and input).
        if (est.seed(m.orientation_timestamp_sample, *seeded)) r.estimator_seeded = 1;
        hold(est, st.input_ns, &r.estimator_missing_input);
        prev_twin = seeded;
        prev_updates = seeded->updates;
        continue;
      }
      hold(est, st.input_ns, &r.estimator_missing_input);
      auto e = est.on_measurement(m, m.header.timestamp);
      // This sample reset the filter (a time jump) and yielded nothing, but the live estimator
      // made an estimate of it: its filter had been reset before, by a sample no estimate names,
      // and started from this one.
      if (!e && st.twin && !est.initialized()) e = est.on_measurement(m, m.header.timestamp);
      after_unnamed = after_unnamed || st.unnamed;
      if (!e) continue;
      ++r.estimator.replayed;
      if (!st.twin) continue;
      // The update counts say how many samples each filter reached since the previous estimate:
      // a difference is a sample the live one reached and the recording lost or no estimate
      // names, or one recorded between the named ones that the live one never saw.
      if (prev_twin) {
        const std::uint64_t live = st.twin->updates - prev_twin->updates;
        const std::uint64_t here = e->updates - prev_updates;
        if (live != here) {
          r.estimator_unnamed += live > here ? live - here : here - live;
          after_unnamed = true;
        }
      }
      prev_twin = st.twin;
      prev_updates = e->updates;
      compare(r.estimator, *e, *st.twin);
      if (after_unnamed) ++r.estimator_after_unnamed;
    }
  }
  // Per stage: controller on the recorded estimates and switch requests. The live controller
  // takes the requests of a wake before its estimates, so a request published just after an
  // estimate of the same wake applied before it: publish order alone may start the swap one
  // period late. The recorded commands name the law that made them (the new law from the swap's
  // first period on), so each change of law in the recorded commands is matched to the next
  // request for that law, which is applied just before that estimate; the other requests (for
  // the law already running, or refused ones) change nothing and apply in publish order.
  // The chained pass below applies the same schedule, by the estimate's sample (its key).
  std::map<Key, std::size_t> apply_before;  // estimate's key -> the request applied before it
  std::vector<bool> matched(rec.switch_requests.size(), false);
  {
    ControllerStage ctl(*kind, model, control_params, controller);
    std::vector<Event> ev;
    add(ev, rec.switch_requests, kSwitch);
    add(ev, rec.estimate, kEstimate);
    in_order(ev);
    auto kind_of_name = [](const auto& name) {
      const std::string_view n(name.data(), strnlen(name.data(), name.size()));
      return n == "lqr"      ? msg::ControllerKind::CONTROLLER_LQR
             : n == "pdplus" ? msg::ControllerKind::CONTROLLER_PDPLUS
                             : msg::ControllerKind::CONTROLLER_NONE;
    };
    std::vector<std::size_t> requests;  // switch requests in publish order
    for (const auto& e : ev)
      if (e.kind == kSwitch) requests.push_back(e.i);
    {
      auto law = controller == "pdplus" ? msg::ControllerKind::CONTROLLER_PDPLUS
                                        : msg::ControllerKind::CONTROLLER_LQR;
      std::size_t next = 0;
      for (const auto& e : ev) {
        if (e.kind != kEstimate) continue;
        const auto twin = rec_wrench.find(key_of(rec.estimate[e.i].msg.header));
        if (twin == rec_wrench.end() || twin->second->controller == law) continue;
        law = twin->second->controller;
        for (std::size_t j = next; j < requests.size(); ++j) {
          if (kind_of_name(rec.switch_requests[requests[j]].msg.controller_name) != law) continue;
          apply_before[key_of(rec.estimate[e.i].msg.header)] = requests[j];
          matched[requests[j]] = true;
          next = j + 1;
          break;
        }
      }
    }
    for (const auto& e : ev) {
      if (e.kind == kSwitch) {
        if (!matched[e.i]) ctl.on_switch_request(rec.switch_requests[e.i].msg);
        continue;
      }
      if (const auto it = apply_before.find(key_of(rec.estimate[e.i].msg.header));
          it != apply_before.end())
        ctl.on_switch_request(rec.switch_requests[it->second].msg);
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
    // Ingest on every sensor sample, in publish order; told apart by sensor as above.
    std::map<SensorKey, msg::Measurement> replayed;
    for (const auto& e : sensor_events(rec)) {
      const auto m = ingest_one(ingest, e);
      if (m)
        replayed.emplace(SensorKey{key_of(m->header), static_cast<bool>(m->orientation_available)},
                         *m);
    }
    // The estimator on the schedule: each measurement the live estimator consumed, as this config's
    // ingest makes it (none where it now rejects the sample), with the thrusts the live one held.
    // A sample the live chain did not pass to its estimator is not fed (it never saw it). The chain
    // starts at the first orientation measurement this ingest made (a recording that began after
    // the live ingest's first samples lacks the sensor samples of the first measurements), seeded
    // from that step's recorded estimate as the per-stage pass is from the first.
    std::vector<std::pair<std::uint64_t, msg::JointStateEstimate>> out;  // estimate, publish time
    for (const auto& st : steps) {
      const auto it = replayed.find(SensorKey{st.key, st.twin != nullptr});
      if (it == replayed.end()) {
        if (!est.initialized()) ++r.chained_skipped_at_start;
        continue;
      }
      if (!est.initialized() && r.chained_seeded == 0) {
        if (!st.twin) {
          ++r.chained_skipped_at_start;
          continue;
        }
        if (est.seed(it->second.orientation_timestamp_sample, *st.twin)) r.chained_seeded = 1;
        hold(est, st.input_ns, nullptr);
        continue;
      }
      hold(est, st.input_ns, nullptr);
      auto e = est.on_measurement(it->second, st.at);
      if (!e && st.twin && !est.initialized()) e = est.on_measurement(it->second, st.at);
      if (!e) continue;
      out.emplace_back(st.twin ? st.twin->header.timestamp : st.at, *e);
    }
    // The controller on the chained estimates and the recorded switch requests: the per-stage
    // schedule (a request matched to a change of law applies just before that estimate, the
    // others by publish time).
    std::vector<Event> ev;
    add(ev, rec.switch_requests, kSwitch);
    for (std::size_t i = 0; i < out.size(); ++i) ev.push_back({out[i].first, kEstimate, i});
    in_order(ev);
    std::uint64_t t0 = 0;
    std::array<double, 5> sq{};
    std::array<double, 6> sw{};
    for (const auto& ei : ev) {
      if (ei.kind == kSwitch) {
        if (!matched[ei.i]) ctl.on_switch_request(rec.switch_requests[ei.i].msg);
        continue;
      }
      const msg::JointStateEstimate* e = &out[ei.i].second;
      if (const auto a = apply_before.find(key_of(e->header)); a != apply_before.end())
        ctl.on_switch_request(rec.switch_requests[a->second].msg);
      ++r.chained_estimate.replayed;
      const auto it = rec_est.find(key_of(e->header));
      if (it != rec_est.end()) compare(r.chained_estimate, *e, *it->second);
      const auto w = ctl.on_estimate(*e);
      if (w) ++r.chained_wrench.replayed;
      const auto wt = w ? rec_wrench.find(key_of(w->header)) : rec_wrench.end();
      if (wt != rec_wrench.end()) compare(r.chained_wrench, *w, *wt->second);
      if (it == rec_est.end()) continue;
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
    }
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
