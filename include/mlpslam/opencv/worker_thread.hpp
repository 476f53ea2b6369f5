#pragma once
/// @file opencv/worker_thread.hpp
/// One job at a time on a thread that lives as long as its owner: what StereoOrbFrontend runs
/// the right image's extraction on, instead of starting a thread for every frame. The caller
/// hands a job over with start() and collects it with wait(), which rethrows what the job threw.
/// No allocation per job (a function pointer and its argument).

#include <condition_variable>
#include <exception>
#include <mutex>
#include <stop_token>
#include <thread>
#include <utility>

namespace mlpslam::opencv {

class WorkerThread {
public:
    using Job = void (*)(void*);

    WorkerThread() : thread_([this](std::stop_token stop) { loop(stop); }) {}
    WorkerThread(const WorkerThread&) = delete;
    WorkerThread& operator=(const WorkerThread&) = delete;
    /// Stops the thread after the job it runs, if any, and joins it.
    ~WorkerThread() {
        thread_.request_stop();
        thread_.join();
    }

    /// Runs job(argument) on the worker. Call wait() before the next start().
    void start(Job job, void* argument) {
        {
            std::lock_guard lock(mutex_);
            job_ = job, argument_ = argument, pending_ = true, done_ = false;
        }
        wake_.notify_one();
    }

    /// Waits for the job given to start() and rethrows what it threw.
    void wait() {
        std::unique_lock lock(mutex_);
        finished_.wait(lock, [this] { return done_; });
        if (error_) {
            std::exception_ptr e = std::exchange(error_, nullptr);
            std::rethrow_exception(e);
        }
    }

private:
    void loop(std::stop_token stop) {
        std::unique_lock lock(mutex_);
        while (true) {
            if (!wake_.wait(lock, stop, [this] { return pending_; })) return;  // stop requested
            pending_ = false;
            const Job job = job_;
            void* const argument = argument_;
            lock.unlock();
            std::exception_ptr error;
            try {
                job(argument);
            } catch (...) {
                error = std::current_exception();
            }
            lock.lock();
            error_ = error, done_ = true;
            finished_.notify_one();
        }
    }

    std::mutex mutex_;
    std::condition_variable_any wake_;
    std::condition_variable_any finished_;
    Job job_ = nullptr;
    void* argument_ = nullptr;
    bool pending_ = false;
    bool done_ = false;
    std::exception_ptr error_;
    std::jthread thread_;  // last: started after every member it reads exists
};

}  // namespace mlpslam::opencv
