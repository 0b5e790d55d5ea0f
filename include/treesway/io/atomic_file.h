// Forwarding header: AtomicFile moved to the core module (treesway/core/atomic_file.h), so
// that core's PNG writer and every module above it share it. Include that instead.
#pragma once

#include "treesway/core/atomic_file.h"
