// Real-time priority for cella_node's loop: SCHED_FIFO when the process may use it, else
// the highest nice level it may set, else nothing. Says which in the returned text.
#pragma once

#include <string>

namespace cella::node {

/// Tries SCHED_FIFO at `fifo_priority` (1..99; 0 skips it), then nice -10, for the calling thread and
/// locks memory (mlockall) when permitted. Returns a one-line description for the log.
std::string raise_priority(int fifo_priority);

}  // namespace cella::node
