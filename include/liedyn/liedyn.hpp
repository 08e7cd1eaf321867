// liedyn/liedyn.hpp — the whole public interface of liedyn.
#pragma once

#include "liedyn/core/error.hpp"
#include "liedyn/core/scalar.hpp"
#include "liedyn/lie/ceres_manifold.hpp"
#include "liedyn/lie/concept.hpp"
#include "liedyn/lie/se3.hpp"
#include "liedyn/lie/so3.hpp"
#include "liedyn/lie/so3xr3.hpp"
#include "liedyn/version.hpp"
