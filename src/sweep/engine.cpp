// src/sweep/engine.hpp
#include "sweep/engine.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>

namespace daectl::sweep {

void run_variants(const std::vector<std::uint64_t>& indices, unsigned threads, const Evaluate& evaluate, const Record& record,
                  StopFlag& stop, const Tick& tick) {
  if (threads == 0) threads = 1;
  if (threads > indices.size()) threads = static_cast<unsigned>(std::max<std::size_t>(indices.size(), 1));
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  std::condition_variable ready;
  std::deque<VariantOutcome> done;
  unsigned running = threads;

  auto worker = [&] {
    for (;;) {
      if (stop.load()) break;
      const std::size_t i = next.fetch_add(1);
      if (i >= indices.size()) break;
      const auto t0 = std::chrono::steady_clock::now();
      VariantOutcome r;
      try {
        r = evaluate(indices[i], stop);
      } catch (const std::exception& e) {
        r = VariantOutcome{};
        r.status = VariantStatus::kFailed;
        r.message = e.what();
      } catch (...) {
        r = VariantOutcome{};
        r.status = VariantStatus::kFailed;
        r.message = "unknown exception";
      }
      r.index = indices[i];
      r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      {
        const std::lock_guard<std::mutex> lock(mutex);
        done.push_back(std::move(r));
      }
      ready.notify_one();
    }
    {
      const std::lock_guard<std::mutex> lock(mutex);
      --running;
    }
    ready.notify_one();
  };

  std::vector<std::thread> pool;
  pool.reserve(threads);
  for (unsigned t = 0; t < threads; ++t) pool.emplace_back(worker);

  std::exception_ptr failure;
  std::unique_lock<std::mutex> lock(mutex);
  for (;;) {
    ready.wait_for(lock, std::chrono::milliseconds(200), [&] { return !done.empty() || running == 0; });
    while (!done.empty()) {
      VariantOutcome r = std::move(done.front());
      done.pop_front();
      lock.unlock();
      if (!failure) {
        try {
          record(std::move(r));
        } catch (...) {
          failure = std::current_exception();
          stop.store(true);
        }
      }
      lock.lock();
    }
    if (running == 0) break;
    lock.unlock();
    if (tick && !failure) {
      try {
        tick();
      } catch (...) {
        failure = std::current_exception();
        stop.store(true);
      }
    }
    lock.lock();
  }
  lock.unlock();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace daectl::sweep
