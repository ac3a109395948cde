// Software prefetch for the face loops: faces index their vertices in any order, so on a large mesh a face's three
// vertex records are otherwise cache misses; the records of the face this far ahead are fetched while the current
// one is drawn.
#pragma once

#include <cstddef>

namespace cpu_renderer {

constexpr std::size_t face_prefetch_distance = 24;

// Every cache line of records[i]. Inlined by force: GCC 12 deems a function of prefetches alone free of effects and
// drops its calls.
template <typename Record>
[[gnu::always_inline]] inline void prefetch_record(const Record* records, std::size_t i) {
    const char* p = reinterpret_cast<const char*>(records + i);
    for (std::size_t line = 0; line < sizeof(Record); line += 64) __builtin_prefetch(p + line);
}

}  // namespace cpu_renderer
