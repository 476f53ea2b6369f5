#pragma once
/// @file map/bundle_thread.hpp
/// BundleThread: local bundle adjustment on a thread of its own, so that the tracker never waits
/// for it. The tracker fills a BundleProblem (plain data, no reference into the map), hands it
/// over with start(), goes on tracking, and takes the adjusted problem back with collect() once
/// finished() says so (or when it needs the map for the next keyframe: then it asks an
/// InterruptibleBundleAdjuster to stop early, as ORB-SLAM2's tracker interrupts local BA). The map
/// keeps one writer, the tracking thread: the worker touches only the problem it was handed.
/// Eigen only (and the standard library's threads).
/// @note ORB-SLAM2 LocalMapping::Run, InterruptBA; docs/local_map.md "Local BA in its own thread".

#include <mlpslam/map/bundle.hpp>

#include <chrono>
#include <concepts>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <stop_token>
#include <thread>
#include <utility>

namespace mlpslam {

/// Runs one local BA at a time of `Adjuster` on a worker thread. The adjuster is referenced, not
/// owned: it must outlive the BundleThread, and nobody else may use it while busy(). Not
/// copyable or movable (the worker holds `this`). The destructor stops and joins the worker (a
/// job in flight is interrupted and dropped).
template <LocalBundleAdjuster Adjuster>
class BundleThread {
public:
    explicit BundleThread(Adjuster& adjuster) : adjuster_(adjuster), worker_([this](std::stop_token s) { work(s); }) {}
    BundleThread(const BundleThread&) = delete;
    BundleThread& operator=(const BundleThread&) = delete;
    ~BundleThread() {
        {
            const std::lock_guard lock(mutex_);
            job_stop_.request_stop();
        }
        worker_.request_stop();
        wake_.notify_all();
    }

    /// A problem was handed over and not collected yet.
    [[nodiscard]] bool busy() const {
        const std::lock_guard lock(mutex_);
        return state_ != State::Idle;
    }
    /// The job handed over has finished: collect() will not wait.
    [[nodiscard]] bool finished() const {
        const std::lock_guard lock(mutex_);
        return state_ == State::Done;
    }

    /// Hands `problem` over (swapped with the thread's own, so no copy; `problem` comes back from
    /// collect()). Precondition: !busy().
    void start(BundleProblem& problem) {
        {
            const std::lock_guard lock(mutex_);
            std::swap(problem_, problem);
            job_stop_ = std::stop_source{};
            state_ = State::Queued;
        }
        wake_.notify_all();
    }

    /// Takes the job's adjusted problem back into `problem` and returns its result, waiting for it
    /// if it has not finished; with `interrupt`, an InterruptibleBundleAdjuster is asked to end
    /// early first (BundleResult::interrupted). `waited_ms` gets the time spent waiting.
    /// Precondition: busy(). Rethrows what the adjuster threw.
    BundleResult collect(BundleProblem& problem, bool interrupt, double* waited_ms = nullptr) {
        const auto t0 = std::chrono::steady_clock::now();
        std::unique_lock lock(mutex_);
        if (interrupt) job_stop_.request_stop();
        done_.wait(lock, [&] { return state_ == State::Done; });
        if (waited_ms != nullptr)
            *waited_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        std::swap(problem_, problem);
        state_ = State::Idle;
        if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
        return std::move(result_);
    }

    /// start() then collect(): the adjuster's result, on the worker (a LocalBundleAdjuster too).
    BundleResult adjust(BundleProblem& problem) {
        start(problem);
        return collect(problem, false);
    }

private:
    enum class State : unsigned char { Idle, Queued, Running, Done };

    void work(std::stop_token stop) {
        std::unique_lock lock(mutex_);
        for (;;) {
            wake_.wait(lock, stop, [&] { return state_ == State::Queued; });
            if (stop.stop_requested()) return;
            state_ = State::Running;
            const std::stop_token job = job_stop_.get_token();
            lock.unlock();
            BundleResult r;
            std::exception_ptr error;
            try {
                if constexpr (InterruptibleBundleAdjuster<Adjuster>)
                    r = adjuster_.adjust(problem_, job);
                else
                    r = adjuster_.adjust(problem_);
            } catch (...) {
                error = std::current_exception();
            }
            lock.lock();
            result_ = std::move(r);
            error_ = error;
            state_ = State::Done;
            done_.notify_all();
        }
    }

    Adjuster& adjuster_;
    mutable std::mutex mutex_;
    std::condition_variable_any wake_;
    std::condition_variable_any done_;
    State state_ = State::Idle;  // under mutex_
    BundleProblem problem_;
    BundleResult result_;
    std::exception_ptr error_;
    std::stop_source job_stop_;
    std::jthread worker_;  // last: started after every member above exists, joined first
};

/// A local bundle adjuster that runs in the background (BundleThread): LocalMapTracker hands it a
/// problem and takes the result back later instead of calling adjust().
template <class A>
concept BackgroundBundleAdjuster = LocalBundleAdjuster<A> && requires(A& a, BundleProblem& p) {
    a.start(p);
    { a.collect(p, true) } -> std::same_as<BundleResult>;
    { a.busy() } -> std::same_as<bool>;
    { a.finished() } -> std::same_as<bool>;
};

}  // namespace mlpslam
