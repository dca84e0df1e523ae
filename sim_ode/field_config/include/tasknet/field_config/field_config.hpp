#pragma once
// What the ODE field is told and what it computes, without the physics: the field file's settings
// (docs/world.md) and the names of the predicates the field computes. The launcher and lint check
// a scenario against them before any world starts; only tasknet-sim links ODE itself.
//
//   const tasknet::sim_ode::FieldConfig field = tasknet::sim_ode::load_field_config("f.yaml");
//   if (!tasknet::sim_ode::field_predicate_names({"R1", "R2"}, false).count("R1SeeBall")) ...

#include <set>
#include <string>
#include <vector>

namespace tasknet::sim_ode {

struct Vec2 {
  double x = 0, y = 0;
};

// Every dimension in metres, seconds, kilograms, radians. Defaults give the field of docs/world.md.
struct FieldConfig {
  double length = 18,
         width = 12;  // the field; own goal at x = −length/2, opponent goal at +length/2
  double goal_width = 2, goal_depth = 0.6;
  double step = 0.001;  // ODE step
  int quickstep_iterations = 20;
  double ball_radius = 0.11, ball_mass = 0.43;
  double ball_rolling_friction = 0.02;  // contact rho (dContactRolling)
  double ball_restitution = 0.5;
  double robot_radius = 0.25, robot_mass = 20;
  double robot_speed = 1.5;          // m/s when moving without the ball
  double dribble_speed = 0.8;        // m/s with the ball
  double turn_rate = 3.0;            // rad/s
  double motor_force = 400;          // N, plane-2D joint motor limit
  double hold_force = 6;             // N, the grabber's largest pull on the ball
  double hold_lost_distance = 0.25;  // the ball slips away beyond this from the holding point
  double grab_distance = 0.12;       // ball surface within this of the robot's front: graspable
  double kick_speed = 8;             // m/s
  double pass_speed = 4.5;           // m/s at least; more when the receiver is far
  double kick_angle_noise = 0.05;    // rad, standard deviation
  double velocity_noise = 0.1;       // relative standard deviation of commanded speeds
  double aim_tolerance = 0.03;       // rad
  // Aimable2Score also holds when a turn of at most this much faces the goal mouth's centre with
  // a clear shot line ("one rotation away", §7.3.1); 0: only when the heading ray meets the mouth.
  double aim_turn = 0;  // rad
  // GoalOpportunity within this distance of the goal mouth's centre; 0: near the opponent goal.
  double shot_range = 0;                        // m
  double see_range = 8, see_half_angle = 1.05;  // SeeBall
  double close_distance = 0.5;                  // CloseToBall: surface-to-surface
  double near_distance = 1.5;                   // NearBall
  double zone_near = 3;  // |x| ≥ zone_near: near a goal; midfield otherwise
  double fast_speed = 2, stopped_speed = 0.05, moving_speed = 0.2;
  std::vector<Vec2> obstacles;  // static robots
};

// Reads a field file (YAML, docs/world.md): every key optional, an unknown key is an error.
// Throws tasknet::InputError with file:line.
FieldConfig load_field_config(const std::string& path);

// The names Field::predicates computes, for these robots (without ODE: to check a scenario before
// anything starts).
std::set<std::string> field_predicate_names(const std::vector<std::string>& robots, bool single);

// The ODE release the field is built with ("0.16.2", from its pkg-config file: the library
// itself has no version call) and the precision of its headers, e.g. "0.16.2 (double precision)".
std::string ode_version();

}  // namespace tasknet::sim_ode
