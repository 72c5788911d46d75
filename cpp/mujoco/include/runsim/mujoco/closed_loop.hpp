/// \file closed_loop.hpp
/// The closed loop of thesis Fig. 7.1 in C++: KangarooPlant -> controller -> MuJoCo, one 1 kHz
/// tick at a time, with scheduled events (a push) given as data before the run and a per-tick log
/// into preallocated buffers. The controller is the RunningController (running, hopping, walking:
/// `runsim mujoco run` and the gait jobs) or the BalanceController (standing balance and the
/// one-foot swing: `runsim mujoco stand | push | swing`), chosen by the constructor; both fill the
/// same log (docs/log_format.md) and face the same fall test.
///
/// One tick k (t = k dt):
///   mj_step1                   kinematics, M, bias forces, contacts at the current state
///   plant.gather               Measurement (dynamics, CoM state, sole contacts)
///   controller.step            planner -> swing/contact references -> WBC -> torques
///                              (balance: CoM PD law, scheduled foot modes -> WBC -> torques)
///   push schedule              d.xfrc_applied of the base (PushSettings)
///   ctrl = tau; mj_step2       MuJoCo integrates exactly the torques of that tick
///   (substeps - 1) x mj_step
///   log row k, fall test       (FallSettings; the run stops at the first fallen tick)
///
/// The log's com_pos/com_vel are the simulated robot's CoM state (MuJoCo's subtree_com of the
/// simulated model); with model errors or sensing noise the controller sees another one.
///
/// run(n) does not allocate, throw or print (MuJoCo's own warnings aside: they print and write
/// MUJOCO_LOG.TXT, and a MuJoCo error ends the process as it does in any MuJoCo C program);
/// it may be called repeatedly (in chunks, so that a
/// caller can poll for interrupts between them) and releases nothing it does not own: the
/// mjModel/mjData belong to the caller (Python's MjModel/MjData).
#pragma once

#include <memory>
#include <random>

#include <mujoco/mujoco.h>

#include "runsim/control/balance_controller.hpp"
#include "runsim/control/running_controller.hpp"
#include "runsim/mujoco/kangaroo_plant.hpp"
#include "runsim/mujoco/run_log.hpp"

namespace runsim::mujoco {

/// A constant world-frame horizontal force on the base body's CoM for `duration_s`, starting
/// at the middle of a stance of `stance_foot` by the planner's phase clock: the first tick at
/// or after `after_s` at which phase 1 is that foot's stance and t_p,1 >= T_f + T_s / 2. With
/// the balance controller (no phase clock) it starts at the first tick at or after `after_s`
/// (`stance_foot` unused).
struct PushSettings {
  Vec3 force = Vec3::Zero();   ///< N, world frame (zero: no push)
  double duration_s = 0.2;
  int stance_foot = 0;         ///< 0 left, 1 right
  double after_s = 3.0;
};

/// When the robot has fallen (docs/metrics.md).
struct FallSettings {
  double fall_height_m = 0.6;     ///< base origin below this height
  double fall_tilt_deg = 35.0;    ///< torso z axis tilted more than this from vertical
  bool body_contact = true;       ///< a geom other than the soles touching the floor
};

enum class LoopStatus : int {
  kRunning = 0,       ///< ticks left (run() returned after its chunk)
  kCompleted = 1,     ///< the log is full
  kNonFinite = 2,     ///< fell: non-finite state
  kFellHeight = 3,    ///< fell: base too low
  kFellTilt = 4,      ///< fell: torso tilted
  kFellContact = 5,   ///< fell: a body touched the floor
};

const char* to_string(LoopStatus s);

/// Outcome of ClosedLoop::set_push.
enum class SetPushStatus : int {
  kOk = 0,       ///< the new push replaces the old one
  kInvalid = 1,  ///< duration <= 0, stance foot not 0 or 1, or a non-finite force (nothing changed)
  kTooLate = 2,  ///< a push has started, or a tick already run could have started the new one (nothing changed)
};

const char* to_string(SetPushStatus s);

/// Sensing noise and actuation delay of a robustness run (runsim.sim.perturb; defaults: none).
struct PerturbSettings {
  double com_noise_m = 0.0;        ///< std of white noise on the measured CoM position, per axis
  double com_vel_noise_mps = 0.0;  ///< std of white noise on the measured CoM velocity, per axis
  int actuation_delay_ticks = 0;   ///< the torques of tick k act at tick k + this (the first held)
  unsigned long long seed = 0;     ///< seed of the noise (std::mt19937_64)
};

struct LoopSettings {
  int substeps = 1;     ///< MuJoCo steps per control tick
  PushSettings push;
  FallSettings fall;
  PerturbSettings perturb;
};

class ClosedLoop {
 public:
  /// The caller has set d's initial state (mj_forward done). planner.foot_height_m is set here
  /// from the initial foot points. Allocates the log for `capacity` ticks.
  /// \param m_nominal  the model the controller believes in (nullptr: the simulated one). With a
  ///                   nominal model the simulated robot m may differ (mass, CoM, friction: model
  ///                   errors unknown to the controller): each tick the nominal copy is put in the
  ///                   simulated state (qpos, qvel) and the controller's dynamics, CoM and foot
  ///                   points are read from it; the sole contacts are the simulated robot's.
  ClosedLoop(const mjModel* m, mjData* d, planner::PlannerParams planner, const wbc::WbcSettings& wbc,
             const control::ControllerSettings& controller, const LoopSettings& loop, int capacity,
             const mjModel* m_nominal = nullptr);
  /// The balance loop (stand, push, swing): the BalanceController on the simulated model (no
  /// nominal model); wbc.dt is the control period. Allocates the log for `capacity` ticks.
  ClosedLoop(const mjModel* m, mjData* d, const control::BalanceSettings& balance, const wbc::WbcSettings& wbc,
             const LoopSettings& loop, int capacity);
  ~ClosedLoop();

  /// Run up to n more ticks (stops early at a fall or a full log). Returns the status.
  LoopStatus run(int n);

  int ticks() const { return k_; }
  LoopStatus status() const { return status_; }
  /// The value that made the fall test fire (height in m, tilt in deg), NaN otherwise.
  double fall_value() const { return fall_value_; }
  RunLog& log() { return log_; }
  /// The running controller (precondition: a running loop, running_controller() != nullptr).
  const control::RunningController& controller() const { return *ctrl_; }
  /// The running controller, nullptr in a balance loop.
  const control::RunningController* running_controller() const { return ctrl_.get(); }
  /// The balance controller, nullptr in a running loop.
  const control::BalanceController* balance_controller() const { return balance_.get(); }
  /// The WBC of whichever controller drives the loop.
  const wbc::WholeBodyController& wbc() const { return ctrl_ ? ctrl_->wbc() : balance_->wbc(); }
  const KangarooPlant& plant() const { return plant_; }
  const LoopSettings& settings() const { return settings_; }
  double foot_height() const { return foot_height_; }
  /// First tick of the push, -1 if it has not started; its length in ticks.
  int push_start_tick() const { return push_k0_; }
  int push_ticks() const { return push_ticks_; }
  /// First tick at which the current push may start (t = k dt >= after_s, the planner-clock
  /// condition aside); no tick before it depends on the push.
  int push_earliest_tick() const { return earliest_tick(settings_.push.after_s); }
  /// Replace the push schedule of a run that has not reached it yet: allowed while no push has
  /// started and every tick run so far lies before the new push's earliest tick (so that run
  /// was exactly the one the new push would have had). Continuing from here then gives the run
  /// of a loop built with the new push, bit for bit (the log's rows included): one shared
  /// unpushed prefix serves many pushes (runsim.experiments.robot, docs/sweeps.md). Set-up
  /// only (not on the 1 kHz path); it does not allocate.
  SetPushStatus set_push(const PushSettings& push);
  /// Accumulated wall time per stage over every tick run, ns (steady_clock): MuJoCo
  /// (mj_step1 + mj_step2 + substeps), gather, controller step, push and log.
  struct Timing {
    long long physics_ns = 0, gather_ns = 0, controller_ns = 0, log_ns = 0;
  };
  const Timing& timing() const { return timing_; }

 private:
  /// Everything but the controller: checks, the plant(s), the noise source, the log.
  ClosedLoop(const mjModel* m, mjData* d, const LoopSettings& loop, int capacity, double dt, const mjModel* m_nominal,
             int n_preview);
  void write_log(int k, const Vec3& push_now, const double* qpos0, const double* qvel0);
  /// A standard normal draw: Box-Muller on mt19937_64's output (the same stream on every standard
  /// library, unlike std::normal_distribution).
  double gaussian();
  LoopStatus fall_test();
  int earliest_tick(double after_s) const;

  struct DataDeleter {
    void operator()(mjData* d) const { mj_deleteData(d); }
  };
  const mjModel* m_;
  mjData* d_;
  KangarooPlant plant_;                         ///< the simulated robot (contacts, forces, pushes)
  const mjModel* m_nom_ = nullptr;              ///< the controller's nominal model, or null
  std::unique_ptr<mjData, DataDeleter> d_nom_;  ///< its data, put in the simulated state each tick
  std::unique_ptr<KangarooPlant> nominal_;      ///< gathers the controller's view from it
  KangarooPlant* view_;                         ///< the plant the controller's dynamics come from
  std::mt19937_64 rng_;                         ///< noise source (a standardised engine)
  double spare_normal_ = 0.0;                   ///< Box-Muller's second value
  bool have_spare_ = false;
  RowMat delay_buf_;                            ///< (delay + 1) x n_act ring of torque commands
  Vec tau_apply_;
  LoopSettings settings_;
  double foot_height_ = 0.0;
  std::unique_ptr<control::RunningController> ctrl_;   ///< the running loop's controller, or null
  std::unique_ptr<control::BalanceController> balance_;  ///< the balance loop's controller, or null
  control::Measurement meas_;
  RunLog log_;
  Vec qpos0_, qvel0_;
  int k_ = 0;
  int push_k0_ = -1;
  int push_ticks_ = 0;
  LoopStatus status_ = LoopStatus::kRunning;
  double fall_value_;
  double dt_;
  Timing timing_;
  Vec3 true_com_ = Vec3::Zero(), true_com_vel_ = Vec3::Zero();  ///< the simulated robot's (logged)
};

}  // namespace runsim::mujoco
