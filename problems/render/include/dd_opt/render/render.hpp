#pragma once
/// @file
/// Everything in dd_opt::render.

#include <dd_opt/render/colors.hpp>
#include <dd_opt/render/gif.hpp>
#include <dd_opt/render/image.hpp>
#include <dd_opt/render/planar.hpp>
#include <dd_opt/render/plot.hpp>
#include <dd_opt/render/surface.hpp>
