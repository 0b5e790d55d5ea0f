// The module-order check must reject this: core may include nothing above it.
#pragma once
#include "treesway/core/error.h"
#include "treesway/sim/scene.h"
