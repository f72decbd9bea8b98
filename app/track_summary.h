// The line `import` and `digitize` print about the landmark track they wrote.
#pragma once

#include "pipeline/stages.h"

namespace divelab::app {

/// The warnings, then frames, filled samples and left/right exchanges.
void PrintTrack(const pipeline::DigitizeResult& r);

}  // namespace divelab::app
