#include "realtime.hpp"

#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>

#include <cerrno>
#include <cstring>

namespace cella::node {

std::string raise_priority(int fifo_priority) {
  std::string text;
  sched_param p{};
  p.sched_priority = fifo_priority;
  if (fifo_priority <= 0) {
    text = setpriority(PRIO_PROCESS, 0, -10) == 0
               ? "scheduling: SCHED_FIFO not asked for, running at nice -10"
               : "scheduling: SCHED_FIFO not asked for, plain priority";
  } else if (sched_setscheduler(0, SCHED_FIFO, &p) == 0) {
    text = "scheduling: SCHED_FIFO priority " + std::to_string(fifo_priority);
  } else {
    const std::string why = std::strerror(errno);
    if (setpriority(PRIO_PROCESS, 0, -10) == 0) {
      text = "scheduling: SCHED_FIFO not permitted (" + why + "), running at nice -10";
    } else {
      text = "scheduling: SCHED_FIFO not permitted (" + why + "), plain priority";
    }
  }
  // No page faults in the loop: lock what is mapped now and later.
  text += mlockall(MCL_CURRENT | MCL_FUTURE) == 0 ? "; memory locked" : "; memory not locked";
  return text;
}

}  // namespace cella::node
