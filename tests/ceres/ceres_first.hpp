#pragma once
// Include this first in every test file that uses Ceres. Ceres 2.1 logs through glog, whose
// <glog/logging.h> defines CHECK, CHECK_EQ, … — the names of doctest's assertion macros. Ceres'
// headers come first, glog's macros are removed, and then doctest defines its own.
#include <ceres/ceres.h>

#undef CHECK
#undef CHECK_EQ
#undef CHECK_NE
#undef CHECK_LT
#undef CHECK_LE
#undef CHECK_GT
#undef CHECK_GE

#include <doctest/doctest.h>
