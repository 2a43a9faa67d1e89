// flexarm: modelling, simulation and adaptive control of robots with elastic joints.
// Header-only C++17 core of the one-joint benchmark; see spec/SEMANTICS.md.
#pragma once

#include "controller.hpp"
#include "csv.hpp"
#include "dynamics.hpp"
#include "fields.hpp"
#include "parameters.hpp"
#include "projection.hpp"
#include "reference.hpp"
#include "rk4.hpp"
#include "simulate.hpp"
#include "state.hpp"

#define FLEXARM_VERSION_MAJOR 0
#define FLEXARM_VERSION_MINOR 1
#define FLEXARM_VERSION_PATCH 0
