#pragma once
// Walls: rigid bodies with at most one translational degree of freedom, along their normal.
// Their shape (contact/wall_shapes.hpp) is a plane, optionally cut to an annulus about the z
// axis through `point`, or a cylinder coaxial with z through `point`; either may turn about that
// axis at a prescribed angular velocity (axisymmetric: no rotation angle is kept). A kinematic
// wall moves with a prescribed velocity (a strain-rate wall is one whose control sets that
// velocity every step); a stress-controlled wall carries a mass and the load stress * area and
// is solved inside the NLGS like any other body.
#include <limits>
#include <string>
#include <vector>

#include "wetcd/core/vec3.hpp"

namespace wetcd {

struct Wall {
  enum class Control { Kinematic, Stress };
  std::string name;
  Vec3 point;     // a point of the plane (moves with the wall)
  Vec3 normal;    // unit normal, pointing into the grains' side (a cylinder: zero)
  Vec3 velocity;  // current velocity; for stress walls only the normal part is free
  Control control = Control::Kinematic;
  double stress = 0;       // held normal stress (Stress walls), pressure units
  double area = 0;         // loaded area (Stress walls): the present cross-section of the wall box
                           // (core/wall_box.hpp), the domain's along axes no walls bound
  double mass = 0;         // (Stress walls)
  double strain_rate = 0;  // (strain-rate walls) normal speed towards the opposite wall over their distance
  double opposite_distance = 0;  // present distance to the opposite wall of the box, 0: none (WallBox::measure)
  double friction = 0;     // Coulomb coefficient grain-wall
  Vec3 force;              // force the grains exert on the wall over the last step
  // Shape (index in wall_shapes(), contact/wall_shapes.hpp; 0: plane) and its fields.
  int shape = 0;
  double radius = 0;            // cylinder radius
  bool inside = true;           // cylinder: the grains lie inside it
  double r_min = 0;             // plane: annulus [r_min, r_max) of the distance from the axis
  double r_max = std::numeric_limits<double>::infinity();
  double angular_velocity = 0;  // about +z through `point` [rad/time]
  // Whether the wall has an axis (a cylinder, an annulus or a turning plane): its series then
  // holds wall.NAME.torque, the z torque the grains exert on it about the axis (`torque`) and,
  // for a cylinder, `normal_load` (the sum of its contacts' normal forces) as wall.NAME.force.
  bool has_axis = false;
  double torque = 0;
  double normal_load = 0;
  // Where the wall stood when the sample's strains began (the scene's point; kept in checkpoints).
  Vec3 initial_point;
  // Its control's step before the contact solve (app/wall_controls.hpp); null: none.
  void (*advance)(Wall&, double dt) = nullptr;

  double inv_mass() const { return control == Control::Stress ? 1.0 / mass : 0.0; }
  double normal_position() const { return dot(point, normal); }
};

}  // namespace wetcd
