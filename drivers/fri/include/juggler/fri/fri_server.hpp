#pragma once
// The robot side of FRI 1.x, for juggler-emulator (and the client's tests): plays a Sunrise
// controller running an FRI joint-position overlay.
//
// No thread of its own. The caller (the emulator's real-time loop) calls, every send period:
//   server.poll_answers();              // drain the client's answers to earlier messages
//   server.send_monitor(snapshot);      // evaluate the last period, update quality and session,
//                                       // send the next monitoring message
//   plant.servo_to(server.commanded_position());
// Session: IDLE (before open) -> MONITORING_WAIT (quality below GOOD) -> MONITORING_READY ->
// COMMANDING_WAIT (overlay started; the client must answer with the interpolator's position) ->
// COMMANDING_ACTIVE (the client's positions are followed). Quality from answer latency, jitter and
// loss over a sliding window (thresholds: QualityThresholds, README). Commanding ends on a quality
// drop below GOOD (below FAIR with `command_at_fair`, an injected fault), on `answer_timeout_s`
// without a valid answer, and on the "illegal axis delta" safety stop, which latches until
// reset_safety_stop().
//
// The robot model (../shared/reference/facts.md section 6): the robot applies only the answer to
// its newest monitoring message, received before the next one goes out, and holds its
// interpolator position otherwise; each message reports the interpolator position p_k. An applied
// answer A to message k is judged against the interpolator of the two previous robot periods (a
// held period repeats the position: zero velocity; entering COMMANDING_ACTIVE it is at rest):
//   |A - p_k| / T <= qd_max,  |A - 2 p_k + p_{k-1}| / T^2 <= qdd_max,  q_min <= A <= q_max,
// the limits times `delta_slack` (default 1: none), plus rounding allowances only.
//
// Everything is noexcept and allocation-free after open(); one thread. Not thread-safe.
#include <array>
#include <cstdint>
#include <span>
#include <string>

#include "juggler/fri/codec.hpp"
#include "juggler/fri/framing.hpp"
#include "juggler/fri/udp.hpp"
#include "juggler/hal/fields.hpp"
#include "juggler/hal/interfaces.hpp"
#include "juggler/hal/latency_histogram.hpp"

namespace juggler::fri {

/// Our quality model (KUKA publishes none). Over the last `window` periods: `miss` = fraction of
/// periods without a valid answer before the next message went out; `latency` = median answer
/// latency of the on-time answers, `jitter` = their 90th percentile minus the median, both as
/// fractions of the send period. A level is reached when all three are at or below its bounds.
struct QualityThresholds {
  int window = 200;      ///< periods
  int min_samples = 20;  ///< periods before anything above POOR
  double excellent_miss = 0.02, excellent_latency = 0.3, excellent_jitter = 0.15;
  /// GOOD tolerates 30 % misses over the window: 5 % random loss each way plus a loaded client's
  /// own misses is about 12 % (σ 2.3 % over 200 periods), so a lossy but live link stays GOOD;
  /// a client that answers fewer than 70 % of the messages does not.
  /// GOOD's jitter bound is half a period: on this VM a vCPU that idled (HLT; no cpuidle driver)
  /// wakes hundreds of microseconds late, and on a quiet machine the p90 answer latency at 1 ms
  /// was measured 0.31-0.34 period above the median, enough to end commanding at 0.3.
  double good_miss = 0.30, good_latency = 0.6, good_jitter = 0.5;
  double fair_miss = 0.50;
  /// Silence (no valid answer for this long, rounded to whole periods, at least one) that drops
  /// quality to POOR at once. In seconds, not periods: 50 ms rides through random loss and the
  /// stalls of tens of milliseconds this 2-vCPU VM gives even a SCHED_FIFO loop now and then
  /// (20 ms was measured to be too short), and equals the client's 50 ms command expiry.
  double poor_after_silence_s = 0.050;
};
inline constexpr QualityThresholds kDefaultQualityThresholds{};

struct FriServerParams {
  std::string local_address = "127.0.0.1";
  std::uint16_t local_port = 30200;  ///< the controller's own port (0: ephemeral, tests)
  std::string client_address = "127.0.0.1";
  std::uint16_t client_port = 30200;
  int n_joints = kMaxJoints;
  double send_period_s = 0.001;  ///< a whole number of ms in 1-100 ms, sent as sendPeriod
  Framing framing = Framing::kFri1Bare;
  QualityThresholds quality{};
  /// Start the overlay (MONITORING_READY -> COMMANDING_WAIT) as soon as quality allows, as an FRI
  /// application that calls the overlay right after opening the session does.
  bool auto_start_commanding = true;
  /// Consecutive consistent answers in COMMANDING_WAIT before COMMANDING_ACTIVE.
  int commanding_wait_periods = 20;
  /// In COMMANDING_WAIT an answer is consistent when within this of the interpolator's position.
  double wait_tolerance_rad = 1e-6;
  /// Silence (no valid answer for this long, rounded to whole periods, at least one) that ends
  /// commanding (-> MONITORING_READY/WAIT).
  double answer_timeout_s = 0.050;

  // "Illegal axis delta": per-joint limits a command must respect in COMMANDING_ACTIVE, judged
  // per robot period (see the top of this file).
  Joints q_min_rad{};
  Joints q_max_rad{};
  Joints qd_max_rad_s{};
  Joints qdd_max_rad_s2{};
  /// Factor on the velocity and acceleration limits, for experiments only (1.5 = 50 % slack).
  /// 1: the limits as they are, which is what a robot holds a client to.
  double delta_slack = 1.0;
  /// Injected fault: keep COMMANDING_WAIT/ACTIVE at quality FAIR (commanding still ends at POOR
  /// and on the answer timeout). A KUKA controller stops commanding below GOOD, so without this
  /// a client's own FAIR reaction never runs. Entering commanding still needs GOOD.
  bool command_at_fair = false;
  /// The operation mode every monitoring message reports (the emulator's `fri.operation_mode`).
  OperationMode operation_mode = OperationMode::kAutomatic;
};

/// Rounding allowances of the axis-delta check (as rt_core's command monitor): positions near
/// 3 rad carry about 5e-16 rad of error, a second difference over T^2 under 3e-7 rad/s^2.
inline constexpr double kAxisDeltaRelative = 1e-9;
inline constexpr double kAxisDeltaPosition_rad = 1e-9;
inline constexpr double kAxisDeltaVelocity_rad_s = 1e-9;
inline constexpr double kAxisDeltaAcceleration_rad_s2 = 1e-6;

/// One answer as the axis-delta check saw it: the worst joint's finite differences against the
/// interpolator of the two previous robot periods, as fractions of the (unslacked) limits.
struct AxisDeltaVerdict {
  bool position = false;            ///< some joint outside [q_min, q_max]
  bool velocity = false;            ///< some joint over qd_max * delta_slack
  bool acceleration = false;        ///< some joint over qdd_max * delta_slack
  double velocity_ratio = 0.0;      ///< max over joints of |A - p_k| / T / qd_max
  int velocity_joint = 0;           ///< 1-7: the joint of that maximum (0: none moved)
  double acceleration_ratio = 0.0;  ///< max over joints of |A - 2 p_k + p_{k-1}| / T^2 / qdd_max
  int acceleration_joint = 0;
  int position_joint = 0;  ///< 1-7: the first joint outside its limits (0: none)
  [[nodiscard]] bool ok() const noexcept { return !position && !velocity && !acceleration; }
};

/// The largest ratios the check saw over the run, per joint (every judged answer, the rejected
/// one included): how close the client came to the limits, robot period by robot period.
struct AxisDeltaPeaks {
  Joints velocity_ratio{};
  Joints acceleration_ratio{};
};

/// What the emulated robot measures this period.
struct RobotSnapshot {
  Joints q{};               ///< measured joint positions (rad)
  Joints tau{};             ///< measured torques (N m)
  Joints tau_external{};    ///< estimated external torques (N m)
  hal::Nanos stamp_ns = 0;  ///< robot time of the sample (sent as sec + nanosec)
};

/// Hooks for fault injection (the emulator's): see every datagram before it goes out or is decoded.
class WireTap {
 public:
  virtual ~WireTap() = default;
  /// An outgoing monitoring datagram. Return true to send it now; false when dropped or kept to
  /// send later with FriServer::send_raw(). Must not block or allocate.
  virtual bool outgoing(std::span<const std::uint8_t> datagram) noexcept = 0;
  /// A received datagram before decoding; may change the bytes. Return false to drop it.
  virtual bool incoming(std::span<std::uint8_t> datagram) noexcept = 0;
};

struct FriServerCounters {
  RejectCounters rejected;  ///< answers dropped, by reason (incl. kWrongSource)
  std::uint64_t sent = 0;   ///< monitoring messages sent (after the tap)
  std::uint64_t send_errors = 0;
  std::uint64_t answers = 0;             ///< valid answers
  std::uint64_t on_time = 0;             ///< answers to the newest message before the next went out
  std::uint64_t late = 0;                ///< answers to an older message
  std::uint64_t missing = 0;             ///< periods that ended without a valid answer
  std::uint64_t duplicate = 0;           ///< a second answer to the same message
  std::uint64_t unknown_seq = 0;         ///< reflected counter never sent (or too old)
  std::uint64_t inconsistent_wait = 0;   ///< COMMANDING_WAIT answers away from the interpolator
  std::uint64_t no_position = 0;         ///< commanding answers without a joint position
  std::uint64_t illegal_axis_delta = 0;  ///< safety stops
  std::uint64_t illegal_axis_delta_position = 0;      ///< of those, with a joint beyond its limits
  std::uint64_t illegal_axis_delta_velocity = 0;      ///< with a joint over its velocity limit
  std::uint64_t illegal_axis_delta_acceleration = 0;  ///< with a joint over its acceleration limit
  std::uint64_t axis_delta_judged = 0;  ///< COMMANDING_ACTIVE answers the check judged
  /// COMMANDING_ACTIVE periods that ended with no answer applied (missing, late, without a
  /// position): the robot held its interpolator. Counted, never judged.
  std::uint64_t held_periods = 0;
  std::uint64_t commanding_entered = 0;
  std::uint64_t commanding_left = 0;  ///< for any reason
  std::uint64_t left_on_timeout = 0;
  std::uint64_t left_on_quality = 0;
};

/// The fields the emulator's summary reports (`fri_*`), in its order, as `f(name, value)`; not for
/// the loop (names are built).
template <class F>
void for_each_field(const FriServerCounters& c, F&& f) {
  hal::named_fields<
      "sent answers answers_on_time answers_late answers_missing answers_duplicate "
      "answers_unknown_seq inconsistent_wait no_position illegal_axis_delta "
      "illegal_axis_delta_position illegal_axis_delta_velocity illegal_axis_delta_acceleration "
      "axis_delta_judged held_periods commanding_entered commanding_left left_on_timeout "
      "left_on_quality send_errors">(
      f, c.sent, c.answers, c.on_time, c.late, c.missing, c.duplicate, c.unknown_seq,
      c.inconsistent_wait, c.no_position, c.illegal_axis_delta, c.illegal_axis_delta_position,
      c.illegal_axis_delta_velocity, c.illegal_axis_delta_acceleration, c.axis_delta_judged,
      c.held_periods, c.commanding_entered, c.commanding_left, c.left_on_timeout, c.left_on_quality,
      c.send_errors);
  for_each_rejected_field(c.rejected, f);
}

class FriServer {
 public:
  /// `clock` must outlive the server and advance in real time.
  FriServer(FriServerParams params, const hal::Clock& clock);

  /// Binds the socket and starts the session at MONITORING_WAIT, the interpolator at `q0`.
  /// Throws std::runtime_error.
  void open(const Joints& q0);
  /// Ends the session (IDLE, nothing sent).
  void close() noexcept;

  /// Ends the last period (quality, session), then sends the next monitoring message.
  /// Returns kOk, kShutdown when not open, kError when the datagram could not be sent.
  [[nodiscard]] hal::Status send_monitor(const RobotSnapshot& snapshot) noexcept;
  /// Drains the socket, checks every answer; returns the number of valid answers.
  int poll_answers() noexcept;
  /// Sends bytes as they are (a datagram a WireTap held back).
  [[nodiscard]] hal::Status send_raw(std::span<const std::uint8_t> datagram) noexcept;

  /// The overlay's start and stop (the robot application's side).
  void start_commanding() noexcept { commanding_enabled_ = true; }
  void stop_commanding() noexcept;
  /// Clears a latched "illegal axis delta" stop.
  void reset_safety_stop() noexcept { safety_ = Safety::kNormal; }
  /// The quality reported (and acted on) is at most `ceiling` from the next send_monitor() on
  /// (fault injection: kFair for a FAIR window; kExcellent, the default, for none).
  void set_quality_ceiling(Quality ceiling) noexcept { quality_ceiling_ = ceiling; }
  void set_wire_tap(WireTap* tap) noexcept { tap_ = tap; }
  /// Sets the client's port after open() (a client bound to an ephemeral port learns the
  /// controller's port from open(), so one of the two must be told later: tests and benches).
  void set_client_port(std::uint16_t port) noexcept { client_.port = port; }

  [[nodiscard]] Session session() const noexcept { return session_; }
  [[nodiscard]] Quality quality() const noexcept { return quality_; }
  [[nodiscard]] Safety safety() const noexcept { return safety_; }
  /// The interpolator's position: the last accepted command while commanding, else held.
  [[nodiscard]] const Joints& commanded_position() const noexcept { return ipo_q_; }
  /// Answer latency of on-time answers (send of the message to receive of its answer).
  [[nodiscard]] const hal::LatencyHistogram& answer_latency() const noexcept { return latency_; }
  [[nodiscard]] const FriServerCounters& counters() const noexcept { return counters_; }
  /// The worst ratios of the axis-delta check over the run, per joint.
  [[nodiscard]] const AxisDeltaPeaks& axis_delta_peaks() const noexcept { return peaks_; }
  /// The verdict on the answer that last fired the safety stop (all zero: none fired).
  [[nodiscard]] const AxisDeltaVerdict& last_illegal_axis_delta() const noexcept {
    return last_stop_;
  }
  [[nodiscard]] Endpoint local_endpoint() const noexcept { return socket_.local(); }
  /// Where the monitoring messages go (after open()).
  [[nodiscard]] Endpoint client_endpoint() const noexcept { return client_; }
  [[nodiscard]] Framing framing() const noexcept { return params_.framing; }
  /// Window statistics behind the quality (for logs and tests).
  struct LinkStats {
    double miss = 1.0, latency = 0.0, jitter = 0.0;  ///< fractions as in QualityThresholds
    int samples = 0;
    int consecutive_misses = 0;
  };
  [[nodiscard]] const LinkStats& link_stats() const noexcept { return stats_; }

 private:
  struct Sample {
    bool answered = false;
    double latency = 0.0;  // fraction of the period
  };
  void end_period() noexcept;
  void update_quality() noexcept;
  void update_session() noexcept;
  void leave_commanding() noexcept;
  void handle_answer(const CommandMsg& c, hal::Nanos receive_ns) noexcept;
  /// Judges `q` as the answer applied at the next robot period; `v_ratio` and `a_ratio` get each
  /// joint's fractions of its limits.
  [[nodiscard]] AxisDeltaVerdict judge_axis_delta(const Joints& q, Joints& v_ratio,
                                                  Joints& a_ratio) const noexcept;

  FriServerParams params_;
  const hal::Clock& clock_;
  hal::Nanos period_ns_;
  Endpoint client_{};
  UdpSocket socket_;
  WireTap* tap_ = nullptr;
  bool open_ = false;

  Session session_ = Session::kIdle;
  Quality quality_ = Quality::kPoor;
  Safety safety_ = Safety::kNormal;
  int wait_consistent_ = 0;
  int periods_without_answer_ = 0;
  int poor_after_periods_ = 1;  // the two silences in whole periods (open())
  int timeout_periods_ = 1;

  std::uint32_t seq_ = 0;  // the next message's counter
  std::uint32_t last_sent_seq_ = 0;
  hal::Nanos last_sent_ns_ = 0;
  bool have_sent_ = false;
  bool answered_current_ = false;
  double current_latency_ = 0.0;
  std::uint32_t last_client_seq_ = 0;

  Joints ipo_q_{};
  // The interpolator per robot period: p_k as the last message reported it, p_{k-1} the one
  // before (shifted at every send, whatever the tap does with the datagram).
  Joints ipo_reported_{};
  Joints ipo_before_{};
  bool applied_current_ = false;     // an answer to the newest message was applied
  bool commanding_enabled_ = false;  // overlay running (auto start or start_commanding)
  Quality quality_ceiling_ = Quality::kExcellent;
  AxisDeltaPeaks peaks_{};
  AxisDeltaVerdict last_stop_{};

  std::array<Sample, 1000> window_{};   // ring of the last `quality.window` (<= 1000) periods
  std::array<double, 1000> scratch_{};  // latencies for the quantiles
  int window_next_ = 0;
  int window_filled_ = 0;
  LinkStats stats_{};
  hal::LatencyHistogram latency_;
  FriServerCounters counters_;
  std::array<std::uint8_t, kMaxDatagramBytes + 1> rx_{};
  std::array<std::uint8_t, kMaxDatagramBytes> tx_{};
};

}  // namespace juggler::fri
