#include "tasknet/sim_ode/field.hpp"

#include <ode/ode.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "tasknet/core/diagnostic.hpp"
#include "tasknet/core/text.hpp"

namespace tasknet::sim_ode {

using tasknet::InputError;
using tasknet::SourceLocation;

OdeLibrary::OdeLibrary() {
  dInitODE2(0);
  dAllocateODEDataForThread(dAllocateMaskAll);
}
OdeLibrary::~OdeLibrary() {
  dCloseODE();
}

// ---------------------------------------------------------------------------------- geometry

namespace {

constexpr double kPi = std::numbers::pi;

double wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}
double norm(Vec2 v) {
  return std::hypot(v.x, v.y);
}
Vec2 sub(Vec2 a, Vec2 b) {
  return {a.x - b.x, a.y - b.y};
}
Vec2 add(Vec2 a, Vec2 b) {
  return {a.x + b.x, a.y + b.y};
}
Vec2 scale(Vec2 a, double k) {
  return {a.x * k, a.y * k};
}
Vec2 unit(Vec2 v) {
  const double n = norm(v);
  return n > 1e-12 ? scale(v, 1 / n) : Vec2{1, 0};
}
Vec2 dir(double a) {
  return {std::cos(a), std::sin(a)};
}

enum GeomKind : int { kGround = 0, kWall = 1, kBall = 2, kRobot = 3, kObstacle = 4 };
int kind_tags[] = {kGround, kWall, kBall, kRobot, kObstacle};

}  // namespace

ActionKind action_kind(const std::string& name, const std::string& robot) {
  std::string n = name;
  if (!robot.empty() && n.rfind(robot, 0) == 0) n = n.substr(robot.size());
  static const char* kPass = "PassBallTo";
  if (n.rfind(kPass, 0) == 0) return {kPass, n.substr(std::string(kPass).size())};
  return {n, ""};
}

// ---------------------------------------------------------------------------------- field

struct Field::Impl {
  struct Robot {
    std::string tag;
    dBodyID body = nullptr;
    dGeomID geom = nullptr;
    dJointID plane = nullptr;
    bool holding = false;
    ActionKind action{"StandBy", ""};
    double speed_factor = 1;
  };
  const FieldConfig& c;
  std::mt19937_64 rng;
  dWorldID world = nullptr;
  dSpaceID space = nullptr;
  dJointGroupID contacts = nullptr;
  dBodyID ball = nullptr;
  dGeomID ball_geom = nullptr;
  std::vector<Robot> robots;
  int goal = 0;
  double goal_time = -1;

  Impl(const FieldConfig& config, std::uint64_t seed) : c(config), rng(seed) {}

  ~Impl() { destroy(); }

  void destroy() {
    if (contacts) dJointGroupDestroy(contacts);
    if (space) dSpaceDestroy(space);  // destroys its geoms
    if (world) dWorldDestroy(world);  // destroys bodies and joints
    contacts = nullptr;
    space = nullptr;
    world = nullptr;
    robots.clear();
  }

  void wall(double x, double y, double lx, double ly) {
    dGeomID g = dCreateBox(space, lx, ly, 2.0);
    dGeomSetPosition(g, x, y, 0);
    dGeomSetData(g, &kind_tags[kWall]);
  }

  void build(const FieldSetup& setup, std::uint64_t seed) {
    destroy();
    dRandSetSeed(static_cast<unsigned long>(seed));
    world = dWorldCreate();
    dWorldSetGravity(world, 0, 0, -9.81);
    dWorldSetERP(world, 0.2);
    dWorldSetCFM(world, 1e-5);
    dWorldSetQuickStepNumIterations(world, c.quickstep_iterations);
    space = dHashSpaceCreate(nullptr);
    contacts = dJointGroupCreate(0);
    dGeomSetData(dCreatePlane(space, 0, 0, 1, 0), &kind_tags[kGround]);
    const double hl = c.length / 2, hw = c.width / 2, t = 0.2, gw = c.goal_width / 2,
                 gd = c.goal_depth;
    wall(0, hw + t / 2, c.length + 2 * gd + 2 * t, t);  // sides
    wall(0, -hw - t / 2, c.length + 2 * gd + 2 * t, t);
    for (int side : {-1, 1}) {
      const double x = side * (hl + t / 2);
      const double seg = hw - gw;  // end wall beside the goal mouth
      wall(x, gw + seg / 2, t, seg);
      wall(x, -gw - seg / 2, t, seg);
      wall(side * (hl + gd + t / 2), 0, t, c.goal_width + 2 * t);  // back of the goal
      wall(side * (hl + gd / 2), gw + t / 2, gd, t);               // goal sides
      wall(side * (hl + gd / 2), -gw - t / 2, gd, t);
    }
    for (const Vec2& o : c.obstacles) {
      dGeomID g = dCreateCylinder(space, c.robot_radius, 0.5);
      dGeomSetPosition(g, o.x, o.y, 0);
      dGeomSetData(g, &kind_tags[kObstacle]);
    }
    ball = dBodyCreate(world);
    dMass m;
    dMassSetSphereTotal(&m, c.ball_mass, c.ball_radius);
    dBodySetMass(ball, &m);
    ball_geom = dCreateSphere(space, c.ball_radius);
    dGeomSetBody(ball_geom, ball);
    dGeomSetData(ball_geom, &kind_tags[kBall]);
    dBodySetPosition(ball, setup.ball.x, setup.ball.y, c.ball_radius);
    dBodySetLinearVel(ball, setup.ball_velocity.x, setup.ball_velocity.y, 0);
    for (const RobotSetup& rs : setup.robots) {
      Robot r;
      r.tag = rs.tag;
      r.body = dBodyCreate(world);
      dMassSetCylinderTotal(&m, c.robot_mass, 3, c.robot_radius, 0.5);
      dBodySetMass(r.body, &m);
      r.geom = dCreateCylinder(space, c.robot_radius, 0.5);
      dGeomSetBody(r.geom, r.body);
      dGeomSetData(r.geom, &kind_tags[kRobot]);
      dBodySetPosition(r.body, rs.position.x, rs.position.y, 0);
      dMatrix3 R;
      dRFromAxisAndAngle(R, 0, 0, 1, rs.heading);
      dBodySetRotation(r.body, R);
      r.plane = dJointCreatePlane2D(world, nullptr);
      dJointAttach(r.plane, r.body, nullptr);
      dJointSetPlane2DXParam(r.plane, dParamFMax, c.motor_force);
      dJointSetPlane2DYParam(r.plane, dParamFMax, c.motor_force);
      dJointSetPlane2DAngleParam(r.plane, dParamFMax, c.motor_force);
      r.holding = rs.has_ball;
      robots.push_back(r);
      if (rs.has_ball) {
        const Vec2 h = hold_point(robots.back());
        dBodySetPosition(ball, h.x, h.y, c.ball_radius);
      }
    }
    goal = 0;
    goal_time = -1;
  }

  Vec2 pos(dBodyID b) const {
    const dReal* p = dBodyGetPosition(b);
    return {p[0], p[1]};
  }
  Vec2 vel(dBodyID b) const {
    const dReal* v = dBodyGetLinearVel(b);
    return {v[0], v[1]};
  }
  double heading(const Robot& r) const {
    const dReal* R = dBodyGetRotation(r.body);
    return std::atan2(R[4], R[0]);
  }
  Vec2 hold_point(const Robot& r) const {
    return add(pos(r.body), scale(dir(heading(r)), c.robot_radius + c.ball_radius + 0.02));
  }
  const Robot* find(const std::string& tag) const {
    for (const Robot& r : robots)
      if (r.tag == tag) return &r;
    return nullptr;
  }

  static void near_callback(void* data, dGeomID a, dGeomID b) {
    auto* self = static_cast<Impl*>(data);
    const int ka = *static_cast<int*>(dGeomGetData(a)), kb = *static_cast<int*>(dGeomGetData(b));
    const dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
    if (!ba && !bb) return;
    // Robots live in the plane z = 0 (plane-2D joint): the ground does not carry them.
    if ((ka == kRobot && kb == kGround) || (kb == kRobot && ka == kGround)) return;
    dContact contact[4];
    const int n = dCollide(a, b, 4, &contact[0].geom, sizeof(dContact));
    const bool ball_ground = (ka == kBall && kb == kGround) || (kb == kBall && ka == kGround);
    for (int i = 0; i < n; ++i) {
      dSurfaceParameters& s = contact[i].surface;
      if (ball_ground) {
        // Rolling resistance is applied in step(): ODE's per-axis rolling friction stops the
        // smaller velocity component first and bends straight rolls.
        s.mode = dContactApprox1;
        s.mu = 0.8;
      } else {
        s.mode = dContactBounce | dContactApprox1;
        s.mu = 0.1;
        s.bounce = self->c.ball_restitution;
        s.bounce_vel = 0.05;
      }
      dJointID j = dJointCreateContact(self->world, self->contacts, &contact[i]);
      dJointAttach(j, ba, bb);
    }
  }

  void drive(Robot& r, Vec2 target, double face, double speed) {
    const Vec2 p = pos(r.body);
    Vec2 v = scale(sub(target, p), 2.0);
    const double n = norm(v), limit = speed * r.speed_factor;
    if (n > limit) v = scale(v, limit / n);
    const double w = std::clamp(4.0 * wrap(face - heading(r)), -c.turn_rate, c.turn_rate);
    dJointSetPlane2DXParam(r.plane, dParamVel, v.x);
    dJointSetPlane2DYParam(r.plane, dParamVel, v.y);
    dJointSetPlane2DAngleParam(r.plane, dParamVel, w);
  }

  void kick(Robot& r, double speed) {
    r.holding = false;
    const double a = heading(r) + std::normal_distribution<double>(0, c.kick_angle_noise)(rng);
    const Vec2 v = add(vel(r.body), scale(dir(a), speed));
    dBodySetLinearVel(ball, v.x, v.y, 0);
  }

  void control(Robot& r) {
    const Vec2 p = pos(r.body), b = pos(ball);
    const double h = heading(r);
    const double touch = c.robot_radius + c.ball_radius;
    const Vec2 to_ball = unit(sub(b, p));
    const double face_ball = std::atan2(to_ball.y, to_ball.x);
    const Vec2 opp_goal{c.length / 2, 0};
    auto face_of = [&](Vec2 q) { return std::atan2(q.y - p.y, q.x - p.x); };
    const std::string& k = r.action.kind;
    const double hl = c.length / 2, zone_mid = (c.zone_near + hl) / 2;
    if (k == "Move2Ball") {
      drive(r, sub(b, scale(to_ball, touch + 0.1)), face_ball, c.robot_speed);
    } else if (k == "CatchBall") {
      drive(r, sub(b, scale(to_ball, touch)), face_ball, 0.6 * c.robot_speed);
    } else if (k == "MoveBehindBall") {
      // Around the ball, not through it: sideways first, then back, then in behind it.
      const double side = p.y >= b.y ? 1.0 : -1.0;
      Vec2 target{b.x - touch - 0.3, b.y};
      if (p.x > b.x - touch - 0.1) {
        target = std::abs(p.y - b.y) < touch + 0.3 ? Vec2{p.x, b.y + side * (touch + 0.5)}
                                                   : Vec2{b.x - touch - 0.4, p.y};
      }
      drive(r, target, face_ball,
            c.robot_speed);  // keeps the ball in sight (its running-condition)
    } else if (k == "Dribble2Goal") {
      drive(r, {hl - 1.5, std::clamp(p.y, -1.0, 1.0)}, face_of(opp_goal),
            r.holding ? c.dribble_speed : 0);
    } else if (k == "Dribble2KickerPosture") {
      drive(r, {-zone_mid, p.y}, 0, r.holding ? c.dribble_speed : 0);
    } else if (k == "Go2ReceiverPosture") {
      drive(r, {zone_mid, p.y}, face_ball, c.robot_speed);
    } else if (k == "Move2NearOwnGoal") {
      drive(r, {-zone_mid, p.y}, h, c.robot_speed);
    } else if (k == "Move2MidField") {
      drive(r, {0, p.y}, h, c.robot_speed);
    } else if (k == "Move2NearOppGoal") {
      drive(r, {zone_mid, p.y}, h, c.robot_speed);
    } else if (k == "Aim2Score" || k == "Kick2Goal") {
      const double face = face_of(opp_goal);
      drive(r, p, face, 0);
      if (k == "Kick2Goal" && r.holding && std::abs(wrap(face - h)) < c.aim_tolerance)
        kick(r, c.kick_speed);
    } else if (k == "PassBallTo") {
      const Robot* mate = find(r.action.target);
      const double face = mate ? face_of(pos(mate->body)) : h;
      drive(r, p, face, 0);
      if (mate && r.holding && std::abs(wrap(face - h)) < c.aim_tolerance) {
        // Fast enough to roll to the receiver: rolling against ρ·N decelerates at ρ·g/(1.4·r),
        // and a kicked ball keeps 5/7 of its speed once it rolls.
        const double a = c.ball_rolling_friction * 9.81 / (1.4 * c.ball_radius);
        const double d = norm(sub(pos(mate->body), p));
        kick(r, std::min(std::max(c.pass_speed, 1.4 * std::sqrt(2 * a * (d + 0.5))),
                         1.5 * c.kick_speed));
      }
    } else {  // StandBy, Stop and anything unknown: hold the position
      drive(r, p, h, 0);
    }
  }

  void grabber(Robot& r) {
    const Vec2 p = pos(r.body), b = pos(ball);
    if (!r.holding) {
      if (r.action.kind != "CatchBall") return;
      const Vec2 d = sub(b, p);
      const double gap = norm(d) - c.robot_radius - c.ball_radius;
      const double angle = std::abs(wrap(std::atan2(d.y, d.x) - heading(r)));
      const double rel = norm(sub(vel(ball), vel(r.body)));
      if (gap <= c.grab_distance && angle < 0.5 && rel < 5.0) r.holding = true;
      return;
    }
    const Vec2 h = hold_point(r);
    const Vec2 off = sub(h, b);
    if (norm(off) > c.hold_lost_distance) {
      r.holding = false;  // the ball got away
      return;
    }
    Vec2 f = add(scale(off, 300.0), scale(sub(vel(r.body), vel(ball)), 12.0));
    const double n = norm(f);
    if (n > c.hold_force) f = scale(f, c.hold_force / n);
    dBodyAddForce(ball, f.x, f.y, 0);
  }

  // A torque ρ·m·g against the ball's spin about horizontal axes, never reversing it within a
  // step: with ground friction this is isotropic rolling resistance.
  void rolling_resistance() {
    const dReal* p = dBodyGetPosition(ball);
    if (p[2] > c.ball_radius + 0.01) return;  // in the air
    const dReal* w = dBodyGetAngularVel(ball);
    const double wh = std::hypot(w[0], w[1]);
    if (wh < 1e-9) return;
    const double inertia = 0.4 * c.ball_mass * c.ball_radius * c.ball_radius;
    const double torque =
        std::min(c.ball_rolling_friction * c.ball_mass * 9.81, wh * inertia / c.step);
    dBodyAddTorque(ball, -torque * w[0] / wh, -torque * w[1] / wh, 0);
  }

  void keep_planar(Robot& r) {
    const double h = heading(r);
    dMatrix3 R;
    dRFromAxisAndAngle(R, 0, 0, 1, h);
    dBodySetRotation(r.body, R);
    const dReal* w = dBodyGetAngularVel(r.body);
    dBodySetAngularVel(r.body, 0, 0, w[2]);
  }

  void step(double now) {
    for (Robot& r : robots) {
      control(r);
      grabber(r);
    }
    rolling_resistance();
    dSpaceCollide(space, this, &near_callback);
    dWorldQuickStep(world, c.step);
    dJointGroupEmpty(contacts);
    for (Robot& r : robots) keep_planar(r);
    const Vec2 b = pos(ball);
    if (goal == 0 && std::abs(b.x) > c.length / 2 + c.ball_radius) {
      goal = b.x > 0 ? 1 : -1;
      goal_time = now;
      for (Robot& r : robots) r.holding = false;
    }
    // The net holds a scored ball until it is put back (it must not bounce out into the field).
    if (goal != 0) {
      dBodySetLinearVel(ball, 0, 0, 0);
      dBodySetAngularVel(ball, 0, 0, 0);
    }
  }
};

Field::Field(const FieldConfig& config, std::uint64_t seed)
    : config_(config), impl_(std::make_unique<Impl>(config_, seed)) {}
Field::~Field() = default;

void Field::reset(const FieldSetup& setup) {
  impl_->build(setup, static_cast<std::uint64_t>(impl_->rng()));
  time_ = 0;
  steps_ = 0;
}

void Field::place_ball(Vec2 at) {
  dBodySetPosition(impl_->ball, at.x, at.y, config_.ball_radius);
  dBodySetLinearVel(impl_->ball, 0, 0, 0);
  dBodySetAngularVel(impl_->ball, 0, 0, 0);
  for (auto& r : impl_->robots) r.holding = false;
  impl_->goal = 0;
}

void Field::command(const std::string& robot, const std::vector<std::string>& actions) {
  for (auto& r : impl_->robots) {
    if (r.tag != robot) continue;
    const ActionKind next =
        actions.empty() ? ActionKind{"StandBy", ""} : action_kind(actions.back(), robot);
    if (next.kind != r.action.kind || next.target != r.action.target) {
      r.action = next;
      // Speed noise: each new command moves at its own pace (seeded).
      r.speed_factor = std::clamp(
          1 + std::normal_distribution<double>(0, config_.velocity_noise)(impl_->rng), 0.3, 1.7);
    }
  }
}

void Field::run_until(double time) {
  while (time_ + config_.step / 2 < time) {
    impl_->step(time_);
    ++steps_;
    time_ = static_cast<double>(steps_) * config_.step;
  }
}

Vec2 Field::ball() const {
  return impl_->pos(impl_->ball);
}
Vec2 Field::ball_velocity() const {
  return impl_->vel(impl_->ball);
}
Vec2 Field::robot(const std::string& tag) const {
  const auto* r = impl_->find(tag);
  return r ? impl_->pos(r->body) : Vec2{};
}
double Field::heading(const std::string& tag) const {
  const auto* r = impl_->find(tag);
  return r ? impl_->heading(*r) : 0;
}
bool Field::holding(const std::string& tag) const {
  const auto* r = impl_->find(tag);
  return r && r->holding;
}
int Field::goal() const {
  return impl_->goal;
}

std::map<std::string, bool> Field::predicates(bool single) const {
  const FieldConfig& c = config_;
  std::map<std::string, bool> out;
  const Vec2 b = ball(), bv = ball_velocity();
  const double hl = c.length / 2;
  // Ball zones partition the x axis: exclusive and exhaustive by construction.
  out["BallOwnGoal"] = b.x < -hl;
  out["BallNearOwnGoal"] = b.x >= -hl && b.x <= -c.zone_near;
  out["BallMidField"] = b.x > -c.zone_near && b.x < c.zone_near;
  out["BallNearOppGoal"] = b.x >= c.zone_near && b.x <= hl;
  out["BallOppGoal"] = b.x > hl;
  const double speed = norm(bv);
  out["BallMovingToOwnGoal"] = bv.x < -c.moving_speed;
  out["BallMovingToOppGoal"] = bv.x > c.moving_speed;
  out["BallFast"] = speed > c.fast_speed;
  out["BallStopped"] = speed < c.stopped_speed;
  for (const auto& r : impl_->robots) {
    const Vec2 p = impl_->pos(r.body), v = impl_->vel(r.body);
    const double h = impl_->heading(r);
    const Vec2 d = sub(b, p);
    const double gap = norm(d) - c.robot_radius - c.ball_radius;
    const double bearing = std::abs(wrap(std::atan2(d.y, d.x) - h));
    const Vec2 goal_mouth{hl, 0};
    const double to_goal = std::atan2(goal_mouth.y - p.y, goal_mouth.x - p.x);
    // The heading ray meets the goal line within the mouth.
    bool aimable = false;
    if (std::cos(h) > 1e-6) {
      const double y_at_line = p.y + std::tan(h) * (hl - p.x);
      aimable = std::abs(y_at_line) < c.goal_width / 2;
    }
    const double turn_to_goal = std::abs(wrap(to_goal - h));
    bool clear = true;  // no obstacle or other robot within a robot radius of the shot line
    auto blocks = [&](Vec2 q) {
      const Vec2 seg = sub(goal_mouth, p);
      const double len = norm(seg);
      const double s =
          std::clamp(((q.x - p.x) * seg.x + (q.y - p.y) * seg.y) / (len * len), 0.0, 1.0);
      return norm(sub(q, add(p, scale(seg, s)))) < 2 * c.robot_radius && s > 0;
    };
    for (const Vec2& o : c.obstacles) clear = clear && !blocks(o);
    for (const auto& other : impl_->robots)
      if (other.tag != r.tag) clear = clear && !blocks(impl_->pos(other.body));
    std::map<std::string, bool> mine;
    mine["NearOwnGoal"] = p.x <= -c.zone_near;
    mine["MidField"] = p.x > -c.zone_near && p.x < c.zone_near;
    mine["NearOppGoal"] = p.x >= c.zone_near;
    mine["SeeBall"] = norm(d) <= c.see_range && bearing <= c.see_half_angle;
    mine["CloseToBall"] = gap <= c.close_distance;
    mine["NearBall"] = gap <= c.near_distance;
    mine["HasBall"] = r.holding;
    mine["IsBehindBall"] =
        p.x < b.x - c.robot_radius && std::abs(p.y - b.y) < c.robot_radius + c.ball_radius;
    mine["RobotStopped"] = norm(v) < c.stopped_speed;
    mine["Aimable2Score"] = aimable || (c.aim_turn > 0 && turn_to_goal <= c.aim_turn && clear);
    const bool in_range =
        c.shot_range > 0 ? norm(sub(goal_mouth, p)) <= c.shot_range : p.x >= c.zone_near;
    mine["GoalOpportunity"] = r.holding && in_range && clear && turn_to_goal < 0.5;
    for (const auto& [name, value] : mine) {
      if (name == "NearOwnGoal" || name == "MidField" || name == "NearOppGoal") {
        out[r.tag + name] = value;
        if (single) {
          out["Robot" + name] = value;
          out[name] = value;
        }
      } else {
        out[r.tag + name] = value;
        if (single) out[name] = value;
      }
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------- set-up

FieldSetup setup_from_predicates(const FieldConfig& c, const std::vector<std::string>& robots,
                                 const std::set<std::string>& t, bool single) {
  auto is = [&](const std::string& name) { return t.count(name) > 0; };
  const double hl = c.length / 2, zone_mid = (c.zone_near + hl) / 2;
  FieldSetup s;
  s.ball = {0, 0};
  if (is("BallNearOwnGoal")) s.ball.x = -zone_mid;
  if (is("BallNearOppGoal")) s.ball.x = zone_mid;
  if (is("BallOwnGoal")) s.ball.x = -hl - c.goal_depth / 2;
  if (is("BallOppGoal")) s.ball.x = hl + c.goal_depth / 2;
  const int n = static_cast<int>(robots.size());
  for (int i = 0; i < n; ++i) {
    const std::string& tag = robots[static_cast<std::size_t>(i)];
    auto has = [&](const std::string& name) { return is(tag + name) || (single && is(name)); };
    auto zone = [&](const std::string& name) {
      return is(tag + name) || (single && (is("Robot" + name) || is(name)));
    };
    RobotSetup r;
    r.tag = tag;
    r.position = {0, -c.width / 4 + (n > 1 ? c.width / 2 * i / (n - 1) : 0)};
    if (zone("NearOwnGoal"))
      r.position.x = -zone_mid;
    else if (zone("MidField"))
      r.position.x = std::clamp(s.ball.x, -c.zone_near + 0.6, c.zone_near - 0.6) - 1.0;
    else if (zone("NearOppGoal"))
      r.position.x = zone_mid;
    r.has_ball = has("HasBall");
    if (r.has_ball || has("CloseToBall")) {
      // Next to the ball, behind it (towards the own goal), facing the opponent goal.
      r.position = {s.ball.x - (c.robot_radius + c.ball_radius + (r.has_ball ? 0.02 : 0.2)),
                    s.ball.y};
      r.heading = 0;
    } else {
      r.heading = std::atan2(s.ball.y - r.position.y, s.ball.x - r.position.x);
      if (!has("SeeBall")) r.heading = wrap(r.heading + kPi);
    }
    s.robots.push_back(r);
  }
  return s;
}

}  // namespace tasknet::sim_ode
