// A fixed set of helper threads that run the shares of a loop, kept for
// their owner's life: the planner runs one loop per rank update, hundreds
// per plan, each too short to pay for starting and joining its threads
// (docs/PERFORMANCE.md, "Threads kept, not started per loop").
#pragma once

#include <algorithm>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace autocal {

class Workers {
 public:
  // `threads` in all: the caller and threads − 1 helpers (none for 1).
  explicit Workers(int threads);
  ~Workers();
  Workers(const Workers&) = delete;
  Workers& operator=(const Workers&) = delete;

  int size() const { return static_cast<int>(helpers_.size()) + 1; }

  // Runs share(t) for every t in [0, shares), share 0 on the calling thread
  // and the others on the helpers, and returns when all have returned.
  // shares ≤ size(). One caller at a time; a share must not throw.
  void Run(int shares, const std::function<void(int)>& share);

 private:
  void Loop(int index);

  std::mutex mutex_;
  std::condition_variable wake_, finished_;
  const std::function<void(int)>* share_ = nullptr;
  int shares_ = 0, pending_ = 0;
  long generation_ = 0;
  bool stop_ = false;
  std::vector<std::thread> helpers_;
};

// fn(begin, end) over [0, n) split into up to workers.size() equal ranges,
// one per `grain` items at least (fewer items run on the caller alone).
template <class F>
void ParallelFor(Workers& workers, int n, int grain, const F& fn) {
  const int shares = std::max(1, std::min(workers.size(), n / grain + 1));
  if (shares == 1) return fn(0, n);
  workers.Run(shares, [&](int t) { fn(n * t / shares, n * (t + 1) / shares); });
}

}  // namespace autocal
