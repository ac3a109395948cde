// One fork-join over threads (issue 13, point 4): the engine's vertex runs and the image's bands share it.
#pragma once

#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace cpu_renderer {

// work(t) for t = 0 .. count - 1, each on its own thread (the calling one takes t = 0); once all have finished,
// the exception of the lowest t that threw is rethrown: for work split in order, the one a serial loop would throw.
template <typename Work>
void fork_join(std::size_t count, Work&& work) {
    std::vector<std::exception_ptr> failures(count);
    const auto guarded = [&](std::size_t t) {
        try {
            work(t);
        } catch (...) {
            failures[t] = std::current_exception();
        }
    };
    std::vector<std::thread> pool;
    for (std::size_t t = 1; t < count; ++t) pool.emplace_back(guarded, t);
    if (count > 0) guarded(0);
    for (std::thread& thread : pool) thread.join();
    for (const std::exception_ptr& failure : failures)
        if (failure) std::rethrow_exception(failure);
}

}  // namespace cpu_renderer
