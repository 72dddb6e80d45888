#pragma once
// Forces of the pore liquid on the grains (chapter Sec. 3.3.1; docs/PORES.md, "Forces on the
// grains"). Pressures are relative to the gas (at 0); suction (p < 0) pulls.
//  - A liquid pore body at pressure p pushes on the part of each grain's surface inside the
//    tetrahedron: F = -p R^2 S, with S the vector area of the unit-sphere patch inside the cone
//    at the grain's centre. Over a grain immersed on every side S sums to zero, so its pore-body
//    forces cancel, as the chapter requires; the chapter's simplification keeps the direction
//    towards the cell centre, which S does (up to the cell's shape).
//  - A meniscus in a throat acts on each of its three grains along e_iT, from the grain's centre
//    towards T (the foot of the meniscus centre on the throat plane), F_i = e_iT (-p) A_eff,i
//    (the chapter's F_ijk), with A_eff,i the area of the triangle C_i A_i1 A_i2: C_i the grain's
//    surface point towards T, A_ij the point of the edge ij on the two grains' radical plane
//    (where a bridge between them has its neck).
#include <array>

#include "wetcd/core/vec3.hpp"
#include "wetcd/pores/meniscus.hpp"

namespace wetcd::pores {

// Vector area (integral of the outward normal) of the unit sphere's patch inside the cone with
// apex `a` spanned by the directions to b, c, d: half the sum over the cone's three plane sides
// of (angle of the side) x (the side's unit normal into the cone).
Vec3 cone_patch_vector_area(Vec3 a, Vec3 b, Vec3 c, Vec3 d);

// Forces on the three grains of a throat from a meniscus of the liquid at `pressure` (gas 0),
// whose foot on the throat plane is T (Meniscus::axis_point).
std::array<Vec3, 3> meniscus_grain_forces(const Throat& t, Vec3 T, double pressure);

}  // namespace wetcd::pores
