#include "base/workers.h"

#include "base/check.h"

namespace autocal {

Workers::Workers(int threads) {
  AUTOCAL_CHECK(threads >= 1, "threads " << threads);
  for (int i = 1; i < threads; ++i) helpers_.emplace_back([this, i] { Loop(i); });
}

Workers::~Workers() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : helpers_) t.join();
}

void Workers::Run(int shares, const std::function<void(int)>& share) {
  AUTOCAL_CHECK(shares >= 1 && shares <= size(), "shares " << shares << " of " << size());
  if (shares == 1) return share(0);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    share_ = &share;
    shares_ = shares;
    pending_ = shares - 1;
    ++generation_;
  }
  wake_.notify_all();
  share(0);
  std::unique_lock<std::mutex> lock(mutex_);
  finished_.wait(lock, [this] { return pending_ == 0; });
  share_ = nullptr;
}

void Workers::Loop(int index) {
  long seen = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
    if (stop_) return;
    seen = generation_;
    if (index >= shares_) continue;
    const std::function<void(int)>& share = *share_;
    lock.unlock();
    share(index);
    lock.lock();
    if (--pending_ == 0) finished_.notify_one();
  }
}

}  // namespace autocal
