#include "runsim/mujoco/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace runsim::mujoco {

const char* to_string(LoopStatus s) {
  switch (s) {
    case LoopStatus::kRunning: return "running";
    case LoopStatus::kCompleted: return "completed";
    case LoopStatus::kNonFinite: return "non-finite state";
    case LoopStatus::kFellHeight: return "base height below the fall height";
    case LoopStatus::kFellTilt: return "torso tilt above the fall tilt";
    case LoopStatus::kFellContact: return "a geom other than the soles touches the floor";
  }
  return "unknown";
}

const char* to_string(SetPushStatus s) {
  switch (s) {
    case SetPushStatus::kOk: return "ok";
    case SetPushStatus::kInvalid: return "invalid push (duration <= 0, stance foot not 0 or 1, or a non-finite force)";
    case SetPushStatus::kTooLate: return "too late: a push has started or the run has passed the new push's earliest tick";
  }
  return "unknown";
}

namespace {
constexpr double kPi = 3.14159265358979323846;

planner::PlannerParams with_foot_height(planner::PlannerParams p, double h) {
  p.foot_height_m = h;
  return p;
}

/// The walking planner's foot point is the measured one, as the running planner's (its floor and
/// mass come with the settings: runsim.sim.mujoco_run derives them from the run config).
control::ControllerSettings with_walking_foot_height(control::ControllerSettings c, double h) {
  c.walking.foot_height_m = h;
  return c;
}

/// Checks that need nothing built yet (so that a bad argument never reaches an allocation).
const mjModel* checked(const mjModel* m, const mjData* d, const LoopSettings& loop, int capacity, double dt) {
  if (!m || !d) throw std::invalid_argument("ClosedLoop: null mjModel or mjData");
  if (capacity < 0) throw std::invalid_argument("ClosedLoop: capacity must be >= 0");
  if (loop.substeps < 1) throw std::invalid_argument("LoopSettings.substeps: must be >= 1");
  if (std::abs(m->opt.timestep * loop.substeps - dt) > 1e-12)
    throw std::invalid_argument("ClosedLoop: model timestep x substeps must equal the control period");
  const PushSettings& p = loop.push;
  if (!(p.duration_s > 0.0)) throw std::invalid_argument("PushSettings.duration_s: must be > 0");
  if (p.stance_foot != 0 && p.stance_foot != 1) throw std::invalid_argument("PushSettings.stance_foot: 0 or 1");
  const PerturbSettings& q = loop.perturb;
  if (!(q.com_noise_m >= 0.0) || !(q.com_vel_noise_mps >= 0.0) || q.actuation_delay_ticks < 0)
    throw std::invalid_argument("PerturbSettings: noise and delay must be >= 0");
  return m;
}

mjData* nominal_data(const mjModel* m_nom, const mjModel* m, const mjData* d) {
  if (!m_nom) return nullptr;
  if (m_nom->nq != m->nq || m_nom->nv != m->nv || m_nom->nu != m->nu)
    throw std::invalid_argument("ClosedLoop: the nominal model must have the simulated model's nq, nv and nu");
  mjData* dn = mj_makeData(m_nom);
  std::copy(d->qpos, d->qpos + m->nq, dn->qpos);
  std::copy(d->qvel, d->qvel + m->nv, dn->qvel);
  mj_forward(m_nom, dn);
  return dn;
}
}  // namespace

ClosedLoop::ClosedLoop(const mjModel* m, mjData* d, const LoopSettings& loop, int capacity, double dt,
                       const mjModel* m_nominal, int n_preview)
    : m_(checked(m, d, loop, capacity, dt)), d_(d), plant_(m, d), m_nom_(m_nominal), d_nom_(nominal_data(m_nominal, m, d)),
      nominal_(m_nominal ? std::make_unique<KangarooPlant>(m_nominal, d_nom_.get()) : nullptr),
      view_(nominal_ ? nominal_.get() : &plant_), rng_(loop.perturb.seed), settings_(loop),
      foot_height_(view_->foot_height()),
      meas_(m->nv, plant_.n_links()),
      log_(capacity, n_preview, m->nq, m->nv, m->nu),
      qpos0_(Vec::Zero(m->nq)), qvel0_(Vec::Zero(m->nv)),
      fall_value_(std::numeric_limits<double>::quiet_NaN()), dt_(dt) {
  const PushSettings& p = settings_.push;
  push_ticks_ = p.force.norm() > 0.0 ? static_cast<int>(std::lround(p.duration_s / dt_)) : 0;
  const PerturbSettings& q = settings_.perturb;
  delay_buf_ = RowMat::Zero(q.actuation_delay_ticks + 1, m->nu);
  tau_apply_ = Vec::Zero(m->nu);
}

ClosedLoop::ClosedLoop(const mjModel* m, mjData* d, planner::PlannerParams planner, const wbc::WbcSettings& wbc,
                       const control::ControllerSettings& controller, const LoopSettings& loop, int capacity,
                       const mjModel* m_nominal)
    : ClosedLoop(m, d, loop, capacity, planner.dt_s, m_nominal, planner.n_preview) {
  ctrl_ = std::make_unique<control::RunningController>(view_->wbc_model(), with_foot_height(planner, foot_height_), wbc,
                                                       with_walking_foot_height(controller, foot_height_));
}

ClosedLoop::ClosedLoop(const mjModel* m, mjData* d, const control::BalanceSettings& balance,
                       const wbc::WbcSettings& wbc, const LoopSettings& loop, int capacity)
    : ClosedLoop(m, d, loop, capacity, wbc.dt, nullptr, planner::PlannerParams().n_preview) {
  balance_ = std::make_unique<control::BalanceController>(plant_.wbc_model(), wbc, balance);
}

ClosedLoop::~ClosedLoop() = default;

int ClosedLoop::earliest_tick(double after_s) const {
  // the smallest k >= 0 with k dt >= after_s - 1e-9: the push test of run(), evaluated exactly as there
  const double lim = after_s - 1e-9;
  int k = std::max(0, static_cast<int>(std::ceil(lim / dt_)));
  while (k > 0 && (k - 1) * dt_ >= lim) --k;
  while (k * dt_ < lim) ++k;
  return k;
}

SetPushStatus ClosedLoop::set_push(const PushSettings& push) {
  if (!(push.duration_s > 0.0) || (push.stance_foot != 0 && push.stance_foot != 1) || !push.force.allFinite() ||
      !std::isfinite(push.after_s))
    return SetPushStatus::kInvalid;
  // no push force has acted so far, and the new push could not have started in a tick already run
  if (push_k0_ >= 0 || k_ > earliest_tick(push.after_s))
    return SetPushStatus::kTooLate;
  settings_.push = push;
  push_ticks_ = push.force.norm() > 0.0 ? static_cast<int>(std::lround(push.duration_s / dt_)) : 0;
  return SetPushStatus::kOk;
}

double ClosedLoop::gaussian() {
  if (have_spare_) {
    have_spare_ = false;
    return spare_normal_;
  }
  constexpr double kScale = 1.0 / 9007199254740992.0;  // 2^-53
  const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * kScale;  // (0, 1]
  const double u2 = static_cast<double>(rng_() >> 11) * kScale;          // [0, 1)
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_normal_ = r * std::sin(2.0 * kPi * u2);
  have_spare_ = true;
  return r * std::cos(2.0 * kPi * u2);
}

LoopStatus ClosedLoop::run(int n) {
  if (status_ != LoopStatus::kRunning) return status_;
  const double Ts = ctrl_ ? ctrl_->planner().params().stance_time_s : 0.0;
  const double Tf = ctrl_ ? ctrl_->planner().params().flight_time_s : 0.0;
  const PushSettings& push = settings_.push;
  using Clock = std::chrono::steady_clock;
  auto ns = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count();
  };
  for (int i = 0; i < n; ++i) {
    if (k_ >= log_.capacity()) return status_ = LoopStatus::kCompleted;
    const int k = k_;
    const double t = k * dt_;
    std::copy(d_->qpos, d_->qpos + m_->nq, qpos0_.data());
    std::copy(d_->qvel, d_->qvel + m_->nv, qvel0_.data());
    if (ctrl_) log_.com_acc.row(k) = ctrl_->com_acc_feedback().transpose();  // fed back at this tick
    else log_.com_acc.row(k).setConstant(std::numeric_limits<double>::quiet_NaN());  // no planner
    const Clock::time_point c0 = Clock::now();
    mj_step1(m_, d_);
    const Clock::time_point c1 = Clock::now();
    if (nominal_) {  // the controller's view: its nominal model in the simulated state
      std::copy(d_->qpos, d_->qpos + m_->nq, d_nom_->qpos);
      std::copy(d_->qvel, d_->qvel + m_->nv, d_nom_->qvel);
      mj_step1(m_nom_, d_nom_.get());
      nominal_->gather(meas_);
      plant_.read_contacts(meas_);  // the contacts are the simulated robot's
      mj_subtreeVel(m_, d_);        // the simulated robot's own CoM state, for the log
      for (int j = 0; j < 3; ++j) {
        true_com_[j] = d_->subtree_com[j];
        true_com_vel_[j] = d_->subtree_linvel[j];
      }
    } else {
      plant_.gather(meas_);
      true_com_ = meas_.com_pos;
      true_com_vel_ = meas_.com_vel;
    }
    const PerturbSettings& q = settings_.perturb;
    if (q.com_noise_m > 0.0 || q.com_vel_noise_mps > 0.0) {
      for (int j = 0; j < 3; ++j) meas_.com_pos[j] += q.com_noise_m * gaussian();
      for (int j = 0; j < 3; ++j) meas_.com_vel[j] += q.com_vel_noise_mps * gaussian();
    }
    const Clock::time_point c2 = Clock::now();
    const control::Command& cmd = ctrl_ ? ctrl_->step(meas_) : balance_->step(meas_);
    const Clock::time_point c3 = Clock::now();
    if (push_ticks_ > 0 && push_k0_ < 0 && t >= push.after_s - 1e-9) {
      if (!ctrl_) {
        push_k0_ = k;  // balance: at after_s
      } else {
        // running: the push starts in the middle of the chosen foot's stance (planner clock)
        const planner::PlannerOutput& plan = ctrl_->plan();
        if (plan.subphase == planner::Subphase::kStance && static_cast<int>(plan.stance_foot) == push.stance_foot &&
            plan.phase_time_s >= Tf + 0.5 * Ts - 0.5 * dt_)
          push_k0_ = k;
      }
    }
    const bool pushing = push_k0_ >= 0 && k < push_k0_ + push_ticks_;
    const Vec3 push_now = pushing ? push.force : Vec3::Zero();
    for (int j = 0; j < 3; ++j) d_->xfrc_applied[6 * plant_.ids().base_body + j] = push_now[j];
    const int nd = q.actuation_delay_ticks;
    if (nd > 0) {  // a ring of nd + 1 commands: this tick's goes in, the one of tick k - nd comes out
      if (k == 0) delay_buf_.rowwise() = cmd.tau.transpose();  // the first command is held
      delay_buf_.row(k % (nd + 1)) = cmd.tau.transpose();
      tau_apply_ = delay_buf_.row((k + 1) % (nd + 1)).transpose();
    } else {
      tau_apply_ = cmd.tau;
    }
    for (int a = 0; a < m_->nu; ++a) d_->ctrl[a] = tau_apply_[a];
    const Clock::time_point c4 = Clock::now();
    mj_step2(m_, d_);
    for (int s = 1; s < settings_.substeps; ++s) mj_step(m_, d_);
    const Clock::time_point c5 = Clock::now();
    write_log(k, push_now, qpos0_.data(), qvel0_.data());
    const Clock::time_point c6 = Clock::now();
    timing_.physics_ns += ns(c0, c1) + ns(c4, c5);
    timing_.gather_ns += ns(c1, c2);
    timing_.controller_ns += ns(c2, c3);
    timing_.log_ns += ns(c3, c4) + ns(c5, c6);
    k_ = k + 1;
    log_.set_rows(k_);
    const LoopStatus fell = fall_test();
    if (fell != LoopStatus::kRunning) return status_ = fell;
  }
  if (k_ >= log_.capacity()) status_ = LoopStatus::kCompleted;
  return status_;
}

void ClosedLoop::write_log(int k, const Vec3& push_now, const double* qpos0, const double* qvel0) {
  RunLog& L = log_;
  const control::GaitReference& r = ctrl_ ? ctrl_->reference() : balance_->reference();
  const wbc::WholeBodyController& w = wbc();
  const int n = ctrl_ ? ctrl_->plan().n : static_cast<int>(L.footstep_target.cols() / 2);
  L.t(k, 0) = k * dt_;
  L.status(k, 0) = ctrl_ ? static_cast<double>(ctrl_->plan().status) : static_cast<double>(planner::PlannerStatus::kOk);
  L.com_pos.row(k) = true_com_.transpose();
  L.com_vel.row(k) = true_com_vel_.transpose();
  L.ref_com_pos.row(k) = r.com_pos.transpose();
  L.ref_com_vel.row(k) = r.com_vel.transpose();
  L.ref_com_acc.row(k) = r.com_acc.transpose();
  L.leg_force.row(k) = r.leg_force.transpose();
  for (int f = 0; f < 2; ++f) {
    L.ref_foot_pos.block<1, 3>(k, 3 * f) = r.foot_pos[f].transpose();
    L.ref_foot_vel.block<1, 3>(k, 3 * f) = r.foot_vel[f].transpose();
    L.ref_foot_acc.block<1, 3>(k, 3 * f) = r.foot_acc[f].transpose();
    L.foot_contact(k, f) = r.foot_contact[f] ? 1.0 : 0.0;
    L.foot_pos.block<1, 3>(k, 3 * f) = meas_.foot_pos.row(f);
    L.foot_contact_actual(k, f) = meas_.sole_contact[f] ? 1.0 : 0.0;
    L.wbc_stance(k, f) = (ctrl_ ? ctrl_->contact_switch(f).stance() : balance_->stance(f)) ? 1.0 : 0.0;
    L.contact_scale(k, f) = w.contact_scale(f == 0 ? wbc::Foot::kLeft : wbc::Foot::kRight);
    L.wbc_foot_ref.block<1, 3>(k, 3 * f) = (ctrl_ ? ctrl_->foot_reference(f) : r.foot_pos[f]).transpose();
  }
  L.subphase(k, 0) = r.support ? 1.0 : 0.0;
  L.stance_foot(k, 0) = static_cast<double>(r.stance_foot);
  L.phase_count(k, 0) = r.phase_count;
  L.phase_time(k, 0) = r.phase_time_s;
  L.cop.row(k) = r.cop.transpose();
  L.gait(k, 0) = static_cast<double>(r.gait);
  L.v_cmd.row(k) = r.v_cmd.transpose();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!ctrl_) {  // balance: no planner, no footsteps (NaN)
    L.cop.row(k).setConstant(nan);
    L.footstep_target.row(k).setConstant(nan);
    L.footstep_desired.row(k).setConstant(nan);
    L.touch_down.row(k).setConstant(nan);
    L.take_off.row(k).setConstant(nan);
  } else if (r.gait != control::GaitKind::kWalking && r.gait != control::GaitKind::kStanding) {
    const planner::PlannerOutput& p = ctrl_->plan();
    for (int a = 0; a < 2; ++a) {
      L.footstep_target.block(k, a * n, 1, n) = p.footstep_target.row(a).head(n);
      L.footstep_desired.block(k, a * n, 1, n) = p.footstep_desired.row(a).head(n);
    }
    for (int a = 0; a < 6; ++a) {
      L.touch_down.block(k, a * n, 1, n) = p.touch_down.row(a).head(n);
      L.take_off.block(k, a * n, 1, n) = p.take_off.row(a).head(n);
    }
  } else {
    // walking: the walking plan's footsteps (the stance foot first) as targets, nothing else
    // of the running plan's (NaN)
    const planner::WalkingOutput& wo = ctrl_->walking_planner()->output();
    L.footstep_desired.row(k).setConstant(nan);
    L.touch_down.row(k).setConstant(nan);
    L.take_off.row(k).setConstant(nan);
    for (int a = 0; a < 2; ++a)
      for (int i = 0; i < n; ++i) L.footstep_target(k, a * n + i) = i < wo.n_steps ? wo.footsteps(a, i) : nan;
  }
  for (int i = 0; i < m_->nq; ++i) L.qpos(k, i) = qpos0[i];
  for (int i = 0; i < m_->nv; ++i) L.qvel(k, i) = qvel0[i];
  L.torques.row(k) = (ctrl_ ? ctrl_->command() : balance_->command()).tau.transpose();
  L.contact_forces.row(k) = w.contact_forces().transpose();
  double fz[2];
  plant_.sole_normal_forces(fz);
  L.mujoco_contact_fz(k, 0) = fz[0];
  L.mujoco_contact_fz(k, 1) = fz[1];
  L.wbc_status(k, 0) = static_cast<double>(w.status());
  L.qp_iterations(k, 0) = w.qp_iterations();
  L.torso_tilt(k, 0) = std::acos(std::clamp(meas_.torso_rot(2, 2), -1.0, 1.0));
  for (int i = 0; i < 3; ++i) L.base_pos(k, i) = qpos0[i];
  L.push_force.row(k) = push_now.transpose();
}

LoopStatus ClosedLoop::fall_test() {
  for (int i = 0; i < m_->nq; ++i)
    if (!std::isfinite(d_->qpos[i])) return LoopStatus::kNonFinite;
  const FallSettings& f = settings_.fall;
  if (d_->qpos[2] < f.fall_height_m) {
    fall_value_ = d_->qpos[2];
    return LoopStatus::kFellHeight;
  }
  const double tilt = std::acos(std::clamp(meas_.torso_rot(2, 2), -1.0, 1.0)) * 180.0 / kPi;
  if (tilt > f.fall_tilt_deg) {
    fall_value_ = tilt;
    return LoopStatus::kFellTilt;
  }
  if (f.body_contact && plant_.body_contact()) return LoopStatus::kFellContact;
  return LoopStatus::kRunning;
}

}  // namespace runsim::mujoco
