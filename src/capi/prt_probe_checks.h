// Checks of a probe grid's description, shared by the probe baker (libopal_bake) and sampling
// (libopal).
#pragma once

#include "core/result.h"
#include "prt/probes/grid.h"

#include <opal/opal_prt.h>

namespace opal::capi {

// Checks a grid info (`name` prefixes the field names in messages) and converts it.
core::Result check_probe_grid(const opal_prt_probe_grid_info& info, const char* name, prt::probes::Grid* grid);

}  // namespace opal::capi
