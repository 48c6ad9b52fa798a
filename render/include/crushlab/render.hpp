#pragma once
// crushlab::render — the headless high-speed camera. One public header for the module.
#include "crushlab/render/camera.hpp"
#include "crushlab/render/gl_context.hpp"
#include "crushlab/render/render_run.hpp"
#include "crushlab/render/pile_settle.hpp"
#include "crushlab/render/rigid_settle.hpp"
#include "crushlab/render/sensor.hpp"
#include "crushlab/render/scene_renderer.hpp"
#include "crushlab/render/scenery.hpp"
