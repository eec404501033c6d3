#pragma once
// The per-frame stages of the pipeline as one debug line (`tofnav -v navigate|track|serve`).

#include "pipeline/pipeline.hpp"

namespace tofnav::app {

/// Logs at debug level: the reference, each tool, the instrument (status, score, why
/// rejected, detected afresh) and the stage times of `result`.
void log_frame_stages(const pipeline::FrameResult& result);

}  // namespace tofnav::app
