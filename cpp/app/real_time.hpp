// The real-time set-up of a run (docs/real-robot.md, "Real time"): memory locked and the loop's
// thread at SCHED_FIFO (--rt-priority), the loop's thread pinned to one CPU and every other thread
// of the process kept off it (--cpu). Each call throws std::runtime_error with the reason and the
// fix when the system refuses.
#pragma once

#include <vector>

namespace quadctl {

// The CPUs this process may run on (sched_getaffinity), ascending.
std::vector<int> allowed_cpus();

// --cpu N: N must be one of allowed_cpus() and another must remain for the other threads; the
// process's affinity (what threads started later inherit: the LCM and log threads) becomes the
// others. Called before any thread starts.
void keep_threads_off_cpu(int cpu);

// The calling thread (the loop's) onto `cpu` alone.
void pin_this_thread(int cpu);

// mlockall(current and future) and SCHED_FIFO at `priority` for the calling thread only: threads
// started before keep their policy, and none is started after by the run.
void enter_real_time(int priority);

}  // namespace quadctl
