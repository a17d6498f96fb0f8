#pragma once
// Everything a C++ user of kido needs, in one include.
#include "kido/build_info.hpp"
#include "kido/ocp/constraint.hpp"
#include "kido/ocp/cost.hpp"
#include "kido/ocp/frame_costs.hpp"
#include "kido/ocp/problem.hpp"
#include "kido/ocp/state_costs.hpp"
#include "kido/riccati/riccati.hpp"
#include "kido/robot/contact.hpp"
#include "kido/robot/contact_kinematics.hpp"
#include "kido/robot/robot.hpp"
#include "kido/solver/solution.hpp"
#include "kido/solver/solver.hpp"
